# Robustness campaign of the 3-D lawnmower survey (auv-campaign, docs/guidance3d.md): the
# mission of lawnmower.yaml with every hydrodynamic coefficient of the true plant off by up to
# ±20 %, a horizontal current of 0-0.5 m/s toward any direction, and the sensors' noise on, a
# new realisation per trial. The controller keeps the coefficient file's model and the YAML's
# nominal model. A trial succeeds when, on every straight leg from mission3d.leg_settle s after
# its turn, the cross-track and depth errors against the leg's line stay <= 0.10 m and no fin
# reaches its limit, and the mission reaches its end. Both 3-D laws run on the same draws.
#   auv-campaign examples/remus/lawnmower_campaign.yaml --workers 2
#   auv-campaign examples/remus/lawnmower_campaign.yaml --seed 7 --workers 2   # second seed
#   auv-campaign examples/remus/lawnmower_campaign.yaml --trial 17 --law robust   # one draw
name: remus-lawnmower
base: lawnmower.yaml
seed: 20240601
trials: 1000
law: all
parameters:
  "plant.scale.*": {dist: uniform, rel: 0.2}
  current.speed: {dist: uniform, low: 0.0, high: 0.5}
  current.direction: {dist: uniform, low: -3.141592653589793, high: 3.141592653589793}
  noise.seed: {dist: uniform, low: 0, high: 1000000000}
