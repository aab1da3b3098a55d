# Robustness campaign on the REMUS 100 (auv-campaign): the variable-depth scenario of
# variable_depth.yaml with every hydrodynamic coefficient of the true plant off by up to ±20 %,
# a horizontal current of 0-0.5 m/s at any heading to the path, and the sensors' noise on, with
# a seed of its own per trial. The controller keeps the coefficient file's model (its
# allocation) and the YAML's vertical-plane nominal model. A trial succeeds when it meets the
# REMUS 100 targets after t_ss (docs/remus100.md): max s_e <= 0.05 m, the stern plane never at
# its limit, its median rate <= 20 % of its rate limit.
#   auv-campaign examples/remus/robustness.yaml --law robust --workers 2
#   auv-campaign examples/remus/robustness.yaml --trial 17 --law robust   # one draw
name: remus-robustness
base: variable_depth.yaml
seed: 20240601
trials: 1000
law: all
parameters:
  # True plant: added mass, hull lift and drag, cross-flow drag, linear damping, fin lift and
  # the propeller's K_T, K_Q, wake and thrust deduction, each x U(0.8, 1.2) (plant.scale.*:
  # docs/remus100.md lists them; mass properties, geometry and actuator limits stay).
  "plant.scale.*": {dist: uniform, rel: 0.2}
  # Ocean current: 0-0.5 m/s horizontally, toward any direction (the path runs north).
  current.speed: {dist: uniform, low: 0.0, high: 0.5}
  current.direction: {dist: uniform, low: -3.141592653589793, high: 3.141592653589793}
  # Sensor noise of variable_depth.yaml, a new realisation per trial.
  noise.seed: {dist: uniform, low: 0, high: 1000000000}
