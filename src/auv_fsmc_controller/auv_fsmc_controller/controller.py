"""The dynamics controller the node runs: one law of auv_fsmc_controller.laws, by name.

ROS-free. ``law`` (``controller.law``):
- ``smc``: fixed kappa_u, kappa_q and the discontinuous sgn of eq. (24);
- ``fsmc``: kappa_u, kappa_q tuned by fuzzy logic, eq. (29); still sgn;
- ``smc_bl``: fixed gains, sgn replaced by sat(e / phi) (a boundary layer; not in the paper);
- ``robust``: no switching term; the lumped disturbance and model error are cancelled by a
  disturbance observer fed with the applied (saturated) wrench (not in the paper; with the
  guidance's command filter, docs/robust_law.md).
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

from auv_fsmc_controller.laws import LAW_NAMES, law_applied, law_module
from auv_fsmc_controller.nominal import ControlOutput, Reference

__all__ = ["LAW_NAMES", "ControlOutput", "DynamicsController", "controller_from_config"]


class DynamicsController:
    """One law with its parameters and state: call :meth:`update` once per control step."""

    def __init__(self, law: str, params: Any) -> None:
        self.law = law
        self.module = law_module(law)
        if not isinstance(params, self.module.Params):
            raise TypeError(f"law {law!r} takes {self.module.__name__}.Params, "
                            f"got {type(params).__name__}")
        self.p = params
        self.state = self.module.start(params)
        self._applied = law_applied(law)

    def update(self, t: float, state: Sequence[float], ref: Reference) -> ControlOutput:
        """Wrench (tau_u, tau_q) for the state (x, z, theta, u, w, q) at time t [s]."""
        self.state, out = self.module.step(self.p, self.state, float(t), state, ref)
        return out

    def retune(self, cfg: Mapping[str, object]) -> None:
        """New parameters of the same law from a validated config; the state carries on
        (a gain changed mid-run acts from the next update)."""
        self.p = self.module.params_from_config(cfg)

    def applied(self, tau_u: float, tau_q: float) -> None:
        """The wrench the actuators achieved for the last update's output [N, N m]."""
        self.state = self._applied(self.p, self.state, float(tau_u), float(tau_q))


def controller_from_config(cfg: Mapping[str, object], law: str | None = None
                           ) -> DynamicsController:
    """The law of a validated flat config (``law`` overrides controller.law)."""
    name = law or str(cfg["controller.law"])
    return DynamicsController(name, law_module(name).params_from_config(cfg))
