# A subset of ros/rosdistro at commit 8468e88ccd523427f9131e39d2af0938f1c298b2
# (2026-08-22, taken 2026-12-20): the entries the suite's package.xml keys resolve through,
# the same data, re-serialised; tests/test_packaging.py runs rosdep offline against it and
# rosdep/auv_suite.yaml.
python3-hypothesis:
  debian:
  - python3-hypothesis
  fedora:
  - python3-hypothesis
  gentoo:
  - dev-python/hypothesis
  ubuntu:
  - python3-hypothesis
python3-matplotlib:
  alpine:
  - py3-matplotlib
  arch:
  - python-matplotlib
  debian:
  - python3-matplotlib
  fedora:
  - python3-matplotlib
  freebsd:
  - math/py-matplotlib
  gentoo:
  - dev-python/matplotlib
  nixos:
  - python3Packages.matplotlib
  openembedded:
  - python3-matplotlib@meta-python
  opensuse:
  - python3-matplotlib
  osx:
    pip:
      depends:
      - pkg-config
      - freetype
      - libpng12-dev
      packages:
      - matplotlib
  rhel:
    '*':
    - python%{python3_pkgversion}-matplotlib
    '7': null
  slackware:
  - python3-matplotlib
  ubuntu:
  - python3-matplotlib
python3-numba:
  debian:
  - python3-numba
  ubuntu:
  - python3-numba
python3-numpy:
  alpine:
  - py3-numpy
  arch:
  - python-numpy
  debian:
  - python3-numpy
  fedora:
  - python3-numpy
  freebsd:
  - math/py-numpy
  gentoo:
  - dev-python/numpy
  nixos:
  - python3Packages.numpy
  openembedded:
  - python3-numpy@openembedded-core
  opensuse:
  - python3-numpy
  rhel:
  - python%{python3_pkgversion}-numpy
  ubuntu:
  - python3-numpy
python3-pytest:
  alpine:
  - py3-pytest
  arch:
  - python-pytest
  debian:
  - python3-pytest
  fedora:
  - python3-pytest
  freebsd:
  - devel/py-pytest
  gentoo:
  - dev-python/pytest
  nixos:
  - python3Packages.pytest
  openembedded:
  - python3-pytest@openembedded-core
  opensuse:
  - python3-pytest
  osx:
    pip:
      packages:
      - pytest
  rhel:
  - python%{python3_pkgversion}-pytest
  ubuntu:
  - python3-pytest
python3-rosbags-pip:
  debian:
    pip:
      packages:
      - rosbags
  osx:
    pip:
      packages:
      - rosbags
  ubuntu:
    pip:
      packages:
      - rosbags
python3-ruff-pip:
  debian:
    pip:
      packages:
      - ruff
  ubuntu:
    pip:
      packages:
      - ruff
python3-scipy:
  arch:
  - python-scipy
  debian:
  - python3-scipy
  fedora:
  - python3-scipy
  freebsd:
  - py37-scipy
  gentoo:
  - sci-libs/scipy
  macports:
  - py37-scipy
  nixos:
  - python3Packages.scipy
  openembedded:
  - python3-scipy@meta-scipy
  opensuse:
  - python3-scipy
  osx:
    pip:
      depends:
      - gfortran
      packages:
      - scipy
  rhel:
  - python%{python3_pkgversion}-scipy
  ubuntu:
  - python3-scipy
python3-yaml:
  alpine:
  - py3-yaml
  arch:
  - python-yaml
  debian:
  - python3-yaml
  fedora:
  - python3-PyYAML
  freebsd:
  - devel/py-pyyaml
  gentoo:
  - dev-python/pyyaml
  nixos:
  - python3Packages.pyyaml
  openembedded:
  - python3-pyyaml@openembedded-core
  opensuse:
  - python3-PyYAML
  osx:
    pip:
      packages:
      - pyyaml
  rhel:
  - python%{python3_pkgversion}-yaml
  ubuntu:
  - python3-yaml
