# rosdep keys the suite's package.xml files use and rosdistro does not define (checked against
# ros/rosdistro 8468e88, 2026-08-22): each installs a PyPI package with pip. Add this file to
# rosdep once, then `rosdep update` (docs/packaging.md):
#   echo "yaml file://$PWD/rosdep/auv_suite.yaml" | \
#     sudo tee /etc/ros/rosdep/sources.list.d/50-auv-suite.list
python3-dask-distributed-pip:  # auv_campaign: --scheduler (dask.distributed)
  debian:
    pip:
      packages: ['dask[distributed]']
  ubuntu:
    pip:
      packages: ['dask[distributed]']
python3-foxglove-sdk-pip:  # auv_live: the Foxglove WebSocket server (import foxglove)
  debian:
    pip:
      packages: [foxglove-sdk]
  ubuntu:
    pip:
      packages: [foxglove-sdk]
python3-mcap-pip:  # auv_evaluation: the raw MCAP reader (import mcap)
  debian:
    pip:
      packages: [mcap]
  ubuntu:
    pip:
      packages: [mcap]
python3-scikit-fuzzy-pip:  # auv_fsmc_controller tests: the reference fuzzy inference (skfuzzy)
  debian:
    pip:
      packages: [scikit-fuzzy]
  ubuntu:
    pip:
      packages: [scikit-fuzzy]
