"""ROS-free vehicle models of the suite: the REMUS 100 in six degrees of freedom.

:mod:`auv_vehicles.remus100` holds the model (plain floats and ``math``, compiled by numba as it
is), :mod:`auv_vehicles.coefficients` the loader of its coefficient file ``remus100.yaml``.
"""

from auv_vehicles.coefficients import (
    DEFAULT_COEFFICIENTS,
    coefficients_from_config,
    load_coefficients,
)

__all__ = ["DEFAULT_COEFFICIENTS", "coefficients_from_config", "load_coefficients"]
