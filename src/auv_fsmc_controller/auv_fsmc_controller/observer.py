"""First-order disturbance observer of the robust law (docs/robust_law.md). ROS-free, floats.

For m v' = tau + F(x) + d it estimates the lumped input disturbance d:
d_hat = p + L m v, p' = -L (tau + F + d_hat), so d_hat' = L (d - d_hat) without
differentiating v (Chen 2000). tau is the wrench actually applied (after the actuator
limit), so the estimate follows the true d through saturation: it cannot wind up.
Explicit Euler at the control rate; d_hat(0) = 0.
"""

from __future__ import annotations


def observer_start(L: float, inertia: float, v: float) -> float:
    """p at the first sample (d_hat = 0 there)."""
    return -L * inertia * v


def observer_step(L: float, inertia: float, h: float, p: float, d_hat: float, applied: float,
                  v: float) -> tuple[float, float]:
    """(p, d_hat) at the new velocity v after h [s]; ``applied`` = tau + F of the last step."""
    if h > 0.0:
        p = p - h * L * (applied + d_hat)
    return p, p + L * inertia * v
