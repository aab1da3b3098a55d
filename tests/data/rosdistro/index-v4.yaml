%YAML 1.1
# A subset of ros/rosdistro at commit 8468e88ccd523427f9131e39d2af0938f1c298b2
# (2026-08-22, taken 2026-12-20): the entries the suite's package.xml keys resolve through,
# the same data, re-serialised; tests/test_packaging.py runs rosdep offline against it and
# rosdep/auv_suite.yaml.
# index-v4.yaml: jazzy only, without its distribution_cache (no network)
---
distributions:
  jazzy:
    distribution:
    - jazzy/distribution.yaml
    distribution_status: active
    distribution_type: ros2
    python_version: 3
type: index
version: 4
