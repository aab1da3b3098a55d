# Campaign over random missions (auv-campaign): the ridge crossing of ridge_crossing.yaml with
# every waypoint depth drawn per trial (the crest, the descent and the final leg move
# independently, so the climb and the descent change slope), plus the paper's model error.
#   auv-campaign examples/missions/random_ridges.yaml                 # 200 draws x both laws
#   auv-campaign examples/missions/random_ridges.yaml --trial 7 --law fsmc   # one draw
name: random_ridges
base: ridge_crossing.yaml  # examples/missions/ridge_crossing.yaml
seed: 20240612
trials: 200
law: both
parameters:
  "path.waypoints.z[0]": {dist: uniform, offset: [-2.0, 2.0]}   # cruise depth 10-14 m
  "path.waypoints.z[1]": {dist: uniform, offset: [-2.0, 2.0]}
  "path.waypoints.z[2]": {dist: uniform, offset: [-2.0, 1.0]}   # crest 4-7 m
  "path.waypoints.z[3]": {dist: uniform, offset: [-2.0, 1.0]}
  "path.waypoints.z[4]": {dist: normal, std: 2.0, clip: [15.0, 25.0]}   # bottom of the descent
  "path.waypoints.z[5]": {dist: normal, std: 2.0, clip: [15.0, 25.0]}
  initial.z: {dist: uniform, offset: [-1.0, 1.0]}
  "plant.*": {dist: uniform, rel: 0.1}
