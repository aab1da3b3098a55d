"""Batched closed loop: N independent vehicles advanced together as numpy arrays.

Every trial has its own parameters (true and nominal coefficients, disturbance, initial
state, path, gains, law): each parameter of :data:`auv_common.config.SCHEMA` becomes an
array of shape (N,). The equations and the discrete-time update order are those of the
scalar cores, written out element-wise in the same association order so the results
agree with :func:`auv_evaluation.closed_loop.run_closed_loop` to rounding:

1. guidance (``auv_los_guidance.guidance.LosGuidance.update``): explicit Euler on s (17),
   path point (30), errors (9), LOS angle (11), U_F (14), eq. (10), q_d (18), u_d (20),
   alpha_dot and q_d_dot from the critically damped differentiator (exact discretisation),
   or q_d, q_d_dot, sigma from the command filter (``CommandFilter``) where it is on;
2. controller (``auv_fsmc_controller.controller.DynamicsController.update``): fuzzy gains
   first (eq. 29, discrete sliding-condition input), then eq. (24) with sgn(0) = 0, clip;
   law robust: disturbance observers (``DisturbanceObserver``) instead of the switching term;
3. plant (``auv_sim_node.plant.Plant.step``): classical RK4 of eqs. (1) + (3) with the
   disturbance (31), inputs held over the period.

Only numpy's transcendental functions differ from ``math`` (by an ulp at most), so a
trial agrees with its scalar run to ~1e-12 while the loop is contracting. Nothing
element-wise depends on an element's position in the batch, so a trial's result does not
depend on which other trials share its batch.

Metrics (the keys of :data:`auv_evaluation.metrics.METRIC_KEYS`) are accumulated online,
so memory is O(N) whatever the duration; a full trajectory capture is optional for small
batches. A trial whose state becomes non-finite stops there, as the scalar loop does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

import numpy as np
from auv_common.config import SCHEMA, ConfigError
from auv_los_guidance.guidance import command_filter_on
from auv_los_guidance.paths import WaypointPath

LAW_CODES = {"smc": 0, "fsmc": 1, "smc_bl": 2, "robust": 3}
# Parameters every trial of one batch must share (the time grid and the path shape).
COMMON = ("scenario.duration", "scenario.t_ss", "sim.dt", "sim.substeps", "path.type")
NUMERIC = tuple(name for name, spec in SCHEMA.items() if spec.kind in (int, float))
# Per-trial metric arrays of a batch (METRIC_KEYS without 'law' and 't_ss', which are
# per batch), then the campaign's own: divergence flag and the time of the last sample.
METRIC_ARRAYS = ("s_e_max_ss", "nu_e_max_ss", "U_e_max_ss", "final_depth_error", "min_depth",
                 "max_depth", "tv_tau_u_ss", "tv_tau_q_ss", "energy_tau_u", "energy_tau_q",
                 "iae_s_e", "saturated_fraction")
# Same names and order as auv_evaluation.closed_loop.COLUMNS.
CAPTURE_COLUMNS = ("t", "x", "z", "theta", "u", "w", "q", "s", "s_dot", "x_F", "z_F", "nu_F",
                   "kappa", "x_e", "z_e", "nu_e", "nu_los", "U", "alpha", "alpha_dot", "u_d",
                   "u_d_dot", "q_d", "q_d_dot", "tau_u", "tau_q", "kappa_u", "kappa_q",
                   "sat_u", "sat_q")
COEFFS = ("m11", "m22", "m33", "d11", "d22", "d33", "du2", "du3", "dw2", "dw3", "dq2", "dq3",
          "B", "l_cb")

PI = math.pi
TWO_PI = 2.0 * math.pi

Progress = Callable[[int], None]


@dataclass
class BatchResult:
    """Per-trial results of :func:`run_batch` (arrays of shape (N,))."""

    metrics: dict[str, np.ndarray]  # METRIC_ARRAYS
    diverged: np.ndarray  # bool: the state became non-finite before the end
    t_end: np.ndarray  # s, time of the last finite sample
    laws: list[str]
    t_ss: float
    dt: float
    trajectory: dict[str, np.ndarray] | None = None  # CAPTURE_COLUMNS, shape (steps, N)

    def trial_metrics(self, i: int) -> dict[str, Any]:
        """Trial i's metrics as the dict :func:`auv_evaluation.metrics.compute_metrics` gives."""
        out: dict[str, Any] = {"law": self.laws[i], "t_ss": self.t_ss}
        out.update({k: float(self.metrics[k][i]) for k in METRIC_ARRAYS})
        return out

    def trial_trajectory(self, i: int) -> dict[str, np.ndarray]:
        """Trial i's captured trajectory, truncated at divergence like the scalar loop."""
        if self.trajectory is None:
            raise ValueError("run_batch(..., capture=True) was not requested")
        rows = int(round(self.t_end[i] / self.dt)) + 1
        return {k: v[:rows, i].copy() for k, v in self.trajectory.items()}


def stack_configs(cfgs: Sequence[Mapping[str, Any]]) -> tuple[dict[str, Any],
                                                               dict[str, np.ndarray]]:
    """Split validated flat configs into the shared values and per-trial float arrays."""
    if not cfgs:
        raise ValueError("run_batch needs at least one config")
    common = {k: cfgs[0][k] for k in COMMON}
    for i, c in enumerate(cfgs):
        for k in COMMON:
            if c[k] != common[k]:
                raise ConfigError(f"parameter '{k}' must be the same for every trial of a "
                                  f"batch: trial 0 has {common[k]!r}, trial {i} has {c[k]!r}")
    arrays = {k: np.array([float(c[k]) for c in cfgs]) for k in NUMERIC}
    return common, arrays


def _all_zero(a: np.ndarray) -> bool:
    return bool(np.all(a == 0.0))


def _damping(lin: np.ndarray, quad: np.ndarray, cub: np.ndarray, zero: bool,
             v: np.ndarray) -> np.ndarray:
    """(d + d2 |v| + d3 v v) as the scalar code forms it; exactly d when d2 = d3 = 0."""
    if zero:
        return lin
    return lin + quad * np.abs(v) + cub * v * v


class _PathArrays:
    """Vectorised paths of auv_los_guidance.paths, one parameter set per trial.

    Waypoint paths: each trial's legs and arcs (``paths.waypoint_segments``) stacked into
    (N, K) arrays; every trial of a batch needs the same number of waypoints. ``s_end``
    holds each trial's mission end (None: the path has no end).
    """

    def __init__(self, path_type: str, P: Mapping[str, np.ndarray],
                 cfgs: Sequence[Mapping[str, Any]] = ()) -> None:
        self.type = path_type
        self.s_end: np.ndarray | None = None
        if path_type == "waypoints":
            segs = []
            for i, c in enumerate(cfgs):
                try:
                    segs.append(WaypointPath(c["path.waypoints.x"], c["path.waypoints.z"],
                                             c["path.waypoints.radius"]).segments)
                except ConfigError as exc:
                    raise ConfigError(f"trial {i} of the batch: {exc}") from None
                if len(segs[-1]) != len(segs[0]):
                    raise ConfigError(f"parameter 'path.waypoints.x': every trial of a batch "
                                      f"needs the same number of waypoints (trial 0: "
                                      f"{len(cfgs[0]['path.waypoints.x'])}, trial {i}: "
                                      f"{len(c['path.waypoints.x'])})")
            table = np.array(segs)  # (N, K, 5): s0, x0, z0, nu0, kappa per segment
            self.seg_s0, self.seg_x0, self.seg_z0, self.seg_nu0, self.seg_kappa = (
                table[:, :-1, j] for j in range(5))  # the last row only marks the end
            self.s_end = table[:, -1, 0]
            self.rows = np.arange(len(segs))
            self.r_norm = np.ones(len(segs))
        elif path_type == "tanh":
            self.z0, self.a = P["path.tanh.z0"], P["path.tanh.a"]
            self.s_c, self.width = P["path.tanh.s_c"], P["path.tanh.width"]
            self.z0a = self.z0 * self.a
            self.m2z0a = -2.0 * self.z0 * self.a
            self.ww = self.width * self.width
        elif path_type == "line":
            gamma = P["path.line.gamma"]
            self.x0, self.z0 = P["path.line.x0"], P["path.line.z0"]
            self.cg, self.sg = np.cos(gamma), np.sin(gamma)
            dx, dz = self.cg, -self.sg
            r2 = dx * dx + dz * dz
            self.r_norm = np.sqrt(r2)
            self.kappa = -(dx * 0.0 - 0.0 * dz) / (r2 * self.r_norm)
            self.nu_F = np.arctan2(-dz, dx)
        elif path_type == "sine":
            self.z0, self.amp = P["path.sine.z0"], P["path.sine.amplitude"]
            self.k = 2.0 * math.pi / P["path.sine.wavelength"]
            self.phase = P["path.sine.phase"]
            self.ampk = self.amp * self.k
            self.m_ampkk = -self.amp * self.k * self.k
        else:
            raise ConfigError(f"path.type: unknown path type {path_type!r}")

    def point(self, s: np.ndarray) -> tuple[np.ndarray, ...]:
        """(x_F, z_F, nu_F, kappa, r_norm) at s, as PathPoint of paths.py."""
        if self.type == "waypoints":  # paths.WaypointPath.point / segment_point
            j = np.clip(np.sum(s[:, None] >= self.seg_s0, axis=1) - 1, 0,
                        self.seg_s0.shape[1] - 1)
            r = self.rows
            kap, nu0 = self.seg_kappa[r, j], self.seg_nu0[r, j]
            sigma = s - self.seg_s0[r, j]
            half = 0.5 * kap * sigma
            small = np.abs(half) < 1e-4
            sinc = np.where(small, 1.0 - half * half / 6.0,
                            np.sin(half) / np.where(small, 1.0, half))
            mid, f = nu0 + half, sigma * sinc
            return (self.seg_x0[r, j] + f * np.cos(mid), self.seg_z0[r, j] - f * np.sin(mid),
                    nu0 + 2.0 * half, kap, self.r_norm)
        if self.type == "line":
            return (self.x0 + s * self.cg, self.z0 - s * self.sg, self.nu_F, self.kappa,
                    self.r_norm)
        if self.type == "tanh":  # eq. (30)
            th = np.tanh((s - self.s_c) / self.width)
            sech2 = 1.0 - th * th
            dz = self.z0a * sech2 / self.width
            ddz = self.m2z0a * sech2 * th / self.ww
            z_F = self.z0 * (1.0 + self.a * th)
        else:
            arg = self.k * s + self.phase
            dz = self.ampk * np.cos(arg)
            ddz = self.m_ampkk * np.sin(arg)
            z_F = self.z0 + self.amp * np.sin(arg)
        r2 = 1.0 + dz * dz  # dx = 1, ddx = 0
        r_norm = np.sqrt(r2)
        kappa = -ddz / (r2 * r_norm)
        return s, z_F, np.arctan2(-dz, 1.0), kappa, r_norm


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Element-wise auv_los_guidance.guidance.wrap_angle: to (-pi, pi]."""
    a = np.fmod(a + PI, TWO_PI)
    return a + (a <= 0.0) * TWO_PI - PI


def sin_difference_quotient(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Element-wise (sin a - sin b)/(a - b) of eq. (14), with the scalar core's series branch."""
    half = 0.5 * (a - b)
    small = np.abs(half) < 1e-4
    sinc = np.where(small, 1.0 - half * half / 6.0, np.sin(half) / np.where(small, 1.0, half))
    return np.cos(0.5 * (a + b)) * sinc


def fuzzy_infer(x: np.ndarray, width: np.ndarray) -> np.ndarray:
    """Element-wise auv_fsmc_controller.fuzzy.infer: five Gaussian sets, COA of singletons."""
    x = np.clip(x, -1.0, 1.0)
    d0 = (x + 1.0) / width  # x - (-1)
    d1 = (x + 0.5) / width
    d2 = x / width
    d3 = (x - 0.5) / width
    d4 = (x - 1.0) / width
    mu0 = np.exp(-0.5 * d0 * d0)
    mu1 = np.exp(-0.5 * d1 * d1)
    mu2 = np.exp(-0.5 * d2 * d2)
    mu3 = np.exp(-0.5 * d3 * d3)
    mu4 = np.exp(-0.5 * d4 * d4)
    num = -mu0 + mu1 * -0.5 + mu3 * 0.5 + mu4  # singletons -1, -0.5, 0, 0.5, 1 in order
    den = mu0 + mu1 + mu2 + mu3 + mu4
    return num / den


class _Differentiator:
    """Element-wise CriticallyDampedDifferentiator, its exp(A h) cached per distinct h."""

    def __init__(self, omega: np.ndarray) -> None:
        self.om = omega
        self.y: np.ndarray | None = None
        self.y_dot = np.zeros_like(omega)
        self._cache: dict[float, tuple[np.ndarray, ...]] = {}

    def coefficients(self, h: float) -> tuple[np.ndarray, ...]:
        c = self._cache.get(h)
        if c is None:
            om = self.om
            c = (np.exp(-om * h), 1.0 + om * h, -om * om * h, 1.0 - om * h)
            if len(self._cache) < 256:
                self._cache[h] = c
        return c

    def update(self, h: float, r: np.ndarray) -> np.ndarray:
        if self.y is None:
            self.y = r
            self.y_dot = np.zeros_like(r)
            return self.y_dot
        if h > 0.0:
            decay, a, b, c = self.coefficients(h)
            e = self.y - r
            e_new = decay * (a * e + h * self.y_dot)
            self.y_dot = decay * (b * e + c * self.y_dot)
            self.y = r + e_new
        return self.y_dot


def run_batch(cfgs: Sequence[Mapping[str, Any]], laws: str | Sequence[str],
              duration: float | None = None, capture: bool = False,
              progress: Progress | None = None, progress_every: int = 250) -> BatchResult:
    """Simulate N validated flat configs together; return their online metrics.

    ``laws``: one law for all trials or one per trial (smc, fsmc, smc_bl). ``duration``
    overrides scenario.duration. ``progress(steps)`` is called every ``progress_every``
    control steps with the number of steps done since the last call.
    """
    common, P = stack_configs(cfgs)
    N = len(cfgs)
    law_list = [laws] * N if isinstance(laws, str) else list(laws)
    if len(law_list) != N:
        raise ValueError(f"{len(law_list)} laws for {N} trials")
    for law in law_list:
        if law not in LAW_CODES:
            raise ConfigError(f"controller.law: unknown law {law!r}; allowed: {list(LAW_CODES)}")
    code = np.array([LAW_CODES[law] for law in law_list])
    is_fsmc = code == 1
    is_bl = code == 2
    any_fsmc, all_fsmc, any_bl = bool(is_fsmc.any()), bool(is_fsmc.all()), bool(is_bl.any())
    is_rob = code == 3
    any_rob = bool(is_rob.any())
    cf_on = np.array([command_filter_on(c, law) for c, law in zip(cfgs, law_list)])
    any_cf = bool(cf_on.any())

    dt = float(common["sim.dt"])
    T = float(common["scenario.duration"] if duration is None else duration)
    t_ss = float(common["scenario.t_ss"])
    n = int(round(T / dt)) + 1
    if (n - 1) * dt < t_ss:
        raise ConfigError(f"run ends at t = {(n - 1) * dt:.3f} s, before t_ss = {t_ss} s")
    substeps = int(common["sim.substeps"])
    h_sub = dt / substeps

    # --- true plant, eqs. (1), (3), (31)
    c = {k: P[f"plant.{k}"] for k in COEFFS}
    p_m11, p_m22, p_m33 = c["m11"], c["m22"], c["m33"]
    p_neg_m22 = -p_m22
    p_m22_m11 = p_m22 - p_m11
    p_Blcb = c["B"] * c["l_cb"]
    p_d11, p_d22, p_d33 = c["d11"], c["d22"], c["d33"]
    p_du2, p_du3, p_dw2, p_dw3, p_dq2, p_dq3 = (c[k] for k in ("du2", "du3", "dw2", "dw3",
                                                               "dq2", "dq3"))
    zu, zw, zq = (_all_zero(p_du2) and _all_zero(p_du3), _all_zero(p_dw2) and _all_zero(p_dw3),
                  _all_zero(p_dq2) and _all_zero(p_dq3))
    d_Ex, d_Ez, d_Eq = P["disturbance.tau_Ex"], P["disturbance.tau_Ez"], P["disturbance.tau_Eq"]
    d_a, d_om, d_ph = P["disturbance.amplitude"], P["disturbance.omega"], P["disturbance.phase"]
    plant_umax, plant_qmax = P["controller.tau_u_max"], P["controller.tau_q_max"]

    def disturbance(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        f = 1.0 + d_a * np.sin(d_om * t + d_ph)
        return d_Ex * f, d_Ez * f, d_Eq * f

    def deriv(th: np.ndarray, u: np.ndarray, w: np.ndarray, q: np.ndarray,
              tau_u: np.ndarray, tau_q: np.ndarray, tau_E: tuple[np.ndarray, ...],
              st: np.ndarray | None = None, ct: np.ndarray | None = None
              ) -> tuple[np.ndarray, ...]:
        tEx, tEz, tEq = tau_E
        if st is None:
            st, ct = np.sin(th), np.cos(th)
        x_dot = u * ct + w * st  # eq. (1)
        z_dot = -u * st + w * ct
        u_dot = (p_neg_m22 * w * q - _damping(p_d11, p_du2, p_du3, zu, u) * u + tau_u
                 + tEx * ct - tEz * st) / p_m11  # eq. (3)
        w_dot = (p_m11 * u * q - _damping(p_d22, p_dw2, p_dw3, zw, w) * w
                 + tEx * st + tEz * ct) / p_m22
        q_dot = (p_m22_m11 * u * w - _damping(p_d33, p_dq2, p_dq3, zq, q) * q
                 - p_Blcb * st + tau_q + tEq) / p_m33
        return x_dot, z_dot, u_dot, w_dot, q_dot

    # --- guidance, eqs. (9)-(20)
    path = _PathArrays(str(common["path.type"]), P, cfgs)
    g_k1, g_k2, g_dz = P["guidance.k1"], P["guidance.k2"], P["guidance.delta_z"]
    g_dz2 = g_dz * g_dz
    g_gamma, g_Ud = P["guidance.gamma"], P["guidance.U_d"]
    g_neg_Ud = -g_Ud
    alpha_diff = _Differentiator(P["guidance.diff_omega"])
    q_d_diff = _Differentiator(P["guidance.diff_omega"])
    s = P["guidance.s0"].copy()
    s_dot = np.zeros(N)
    cf_om, cf_qmax = P["guidance.cf_omega"], P["guidance.cf_q_max"]
    cf_rate = P["guidance.cf_rate_max"]
    cf_neg_qmax, cf_neg_rate = -cf_qmax, -cf_rate
    cf_qc: np.ndarray | None = None
    cf_qc_dot = np.zeros(N)
    cf_xi = np.zeros(N)
    cf_qd_prev = np.zeros(N)

    # --- controller, eq. (24), nominal model
    nm = {k: P[f"nominal.{k}"] for k in COEFFS}
    n_m11, n_m22, n_m33 = nm["m11"], nm["m22"], nm["m33"]
    n_neg_m22_m11 = -(n_m22 - n_m11)
    n_Blcb = nm["B"] * nm["l_cb"]
    nzu = _all_zero(nm["du2"]) and _all_zero(nm["du3"])
    nzq = _all_zero(nm["dq2"]) and _all_zero(nm["dq3"])
    k3, k4 = P["controller.k3"], P["controller.k4"]
    umax, qmax = P["controller.tau_u_max"], P["controller.tau_q_max"]
    neg_umax, neg_qmax = -umax, -qmax
    bl_u, bl_q = P["controller.boundary_layer_u"], P["controller.boundary_layer_q"]
    kappa_u = P["controller.kappa_u"].copy()
    kappa_q = P["controller.kappa_q"].copy()
    f_ku_min, f_ku_max = P["fuzzy.kappa_u_min"], P["fuzzy.kappa_u_max"]
    f_kq_min, f_kq_max = P["fuzzy.kappa_q_min"], P["fuzzy.kappa_q_max"]
    f_sc_u, f_sc_q = P["fuzzy.input_scale_u"], P["fuzzy.input_scale_q"]
    f_rate_u, f_rate_q, f_width = P["fuzzy.rate_u"], P["fuzzy.rate_q"], P["fuzzy.width"]
    e_prev_u = e_prev_q = None
    L_u, L_q = P["controller.dob_omega_u"], P["controller.dob_omega_q"]
    Lm_u, Lm_q = L_u * n_m11, L_q * n_m33
    sig_gain = P["controller.sigma_gain"]
    dob_pu: np.ndarray | None = None
    dob_pq = dob_du = dob_dq = dob_last_u = dob_last_q = np.zeros(N)
    d_ku = np.zeros(N)
    d_kq = np.zeros(N)

    # --- state
    x, z, th = P["initial.x"].copy(), P["initial.z"].copy(), P["initial.theta"].copy()
    u, w, q = P["initial.u"].copy(), P["initial.w"].copy(), P["initial.q"].copy()

    # --- online metrics (auv_evaluation.metrics.compute_metrics)
    U_d = g_Ud
    se_max = np.full(N, -np.inf)
    nue_max = np.full(N, -np.inf)
    Ue_max = np.full(N, -np.inf)
    z_min = np.full(N, np.inf)
    z_max = np.full(N, -np.inf)
    tv_u = np.zeros(N)
    tv_q = np.zeros(N)
    en_u = np.zeros(N)
    en_q = np.zeros(N)
    iae = np.zeros(N)
    n_sat = np.zeros(N)
    fde = np.full(N, np.nan)
    last_k = np.full(N, n - 1)
    alive = np.ones(N, dtype=bool)
    completed = np.zeros(N, dtype=bool)  # missions that reached their last waypoint
    all_alive = True
    k_ss = next(k for k in range(n) if k * dt >= t_ss)
    prev_tau_u = prev_tau_q = None

    traj = ({name: np.empty((n, N)) for name in CAPTURE_COLUMNS} if capture else None)
    since = 0
    t_prev: float | None = None
    err = np.seterr(all="ignore")
    try:
        for k in range(n):
            t = k * dt
            h = 0.0 if t_prev is None else t - t_prev
            t_prev = t
            # 1. guidance (LosGuidance.update)
            s = s + h * s_dot  # explicit Euler on eq. (17)
            x_F, z_F, nu_F, kap, r_norm = path.point(s)
            cF, sF = np.cos(nu_F), np.sin(nu_F)
            ddx, ddz = x - x_F, z - z_F
            x_e = ddx * cF - ddz * sF  # eq. (9)
            z_e = ddx * sF + ddz * cF
            U = np.hypot(u, w)
            alpha = np.arctan2(w, u)
            nu_e = wrap_angle(th - alpha - nu_F)
            nu_los = np.arctan(z_e / g_dz)  # eq. (11)
            U_F = g_k1 * x_e + U * np.cos(nu_e)  # eq. (14)
            s_dot = U_F / r_norm  # eq. (17)
            kU_F = kap * U_F
            z_e_dot = kU_F * x_e - U * np.sin(nu_e)  # eq. (10)
            nu_los_dot = g_dz * z_e_dot / (z_e * z_e + g_dz2)
            alpha_dot = alpha_diff.update(h, alpha)
            sigma = nu_e - nu_los
            q_d = (nu_los_dot + g_gamma * z_e * U * sin_difference_quotient(nu_e, nu_los)
                   - g_k2 * sigma + alpha_dot + kU_F)  # eq. (18)
            q_d_dot = q_d_diff.update(h, q_d)
            if any_cf:  # CommandFilter.update
                q_lim = np.minimum(np.maximum(q_d, cf_neg_qmax), cf_qmax)
                if cf_qc is None:
                    cf_qc = q_lim
                elif h > 0.0:
                    rate = np.minimum(np.maximum(0.5 * cf_om * (q_lim - cf_qc), cf_neg_rate),
                                      cf_rate)
                    cf_xi = cf_xi + h * (cf_qc - cf_qd_prev - g_k2 * cf_xi)
                    cf_qc, cf_qc_dot = (cf_qc + h * cf_qc_dot,
                                        cf_qc_dot + h * (2.0 * cf_om * (rate - cf_qc_dot)))
                cf_qd_prev = q_d
                q_d = np.where(cf_on, cf_qc, q_d)
                q_d_dot = np.where(cf_on, cf_qc_dot, q_d_dot)
                sigma = np.where(cf_on, sigma - cf_xi, sigma)
            sin_a = np.sin(alpha)
            u_d = g_Ud * np.cos(alpha)  # eq. (20)
            u_d_dot = g_neg_Ud * sin_a * alpha_dot

            # 2. controller (DynamicsController.update)
            u_e = u - u_d
            q_e = q - q_d
            if any_fsmc:
                if e_prev_u is not None and h > 0.0:  # FuzzyGain.update, eq. (29)
                    d_ku = f_rate_u * fuzzy_infer(e_prev_u * (u_e - e_prev_u) / h / f_sc_u,
                                                  f_width)
                    d_kq = f_rate_q * fuzzy_infer(e_prev_q * (q_e - e_prev_q) / h / f_sc_q,
                                                  f_width)
                    ku = np.minimum(f_ku_max, np.maximum(f_ku_min, kappa_u + h * d_ku))
                    kq = np.minimum(f_kq_max, np.maximum(f_kq_min, kappa_q + h * d_kq))
                    if all_fsmc:
                        kappa_u, kappa_q = ku, kq
                    else:
                        kappa_u = np.where(is_fsmc, ku, kappa_u)
                        kappa_q = np.where(is_fsmc, kq, kappa_q)
                e_prev_u, e_prev_q = u_e, q_e
            sw_u, sw_q = np.sign(u_e), np.sign(q_e)
            if any_bl:
                sw_u = np.where(is_bl, np.clip(u_e / bl_u, -1.0, 1.0), sw_u)
                sw_q = np.where(is_bl, np.clip(q_e / bl_q, -1.0, 1.0), sw_q)
            st = np.sin(th)
            tau_u = (n_m22 * w * q + _damping(nm["d11"], nm["du2"], nm["du3"], nzu, u) * u
                     + n_m11 * (u_d_dot - (k3 + alpha_dot * np.tan(alpha)) * u_e
                                - kappa_u * sw_u))  # eq. (24)
            tau_q = (n_neg_m22_m11 * u * w + n_Blcb * st
                     + _damping(nm["d33"], nm["dq2"], nm["dq3"], nzq, q) * q
                     + n_m33 * (q_d_dot - k4 * q_e - sigma / g_gamma - kappa_q * sw_q))
            if any_rob:  # DynamicsController._robust with its two DisturbanceObservers
                if dob_pu is None:
                    dob_pu, dob_pq = -Lm_u * u, -Lm_q * q
                elif h > 0.0:
                    dob_pu = dob_pu - h * L_u * (dob_last_u + dob_du)
                    dob_pq = dob_pq - h * L_q * (dob_last_q + dob_dq)
                dob_du, dob_dq = dob_pu + Lm_u * u, dob_pq + Lm_q * q
                f_u = -(n_m22 * w * q + _damping(nm["d11"], nm["du2"], nm["du3"], nzu, u) * u)
                f_q = -(n_neg_m22_m11 * u * w + n_Blcb * st
                        + _damping(nm["d33"], nm["dq2"], nm["dq3"], nzq, q) * q)
                r_u = -f_u + n_m11 * (u_d_dot - (k3 + alpha_dot * np.tan(alpha)) * u_e) - dob_du
                r_q = -f_q + n_m33 * (q_d_dot - k4 * q_e - sig_gain * sigma) - dob_dq
                tau_u = np.where(is_rob, r_u, tau_u)
                tau_q = np.where(is_rob, r_q, tau_q)
            sat_u = (tau_u > umax) | (tau_u < neg_umax)
            sat_q = (tau_q > qmax) | (tau_q < neg_qmax)
            tau_u = np.minimum(np.maximum(tau_u, neg_umax), umax)
            tau_q = np.minimum(np.maximum(tau_q, neg_qmax), qmax)
            if any_rob:
                dob_last_u, dob_last_q = tau_u + f_u, tau_q + f_q
                kappa_u = np.where(is_rob, dob_du / n_m11, kappa_u)
                kappa_q = np.where(is_rob, dob_dq / n_m33, kappa_q)

            # metrics of row k
            s_e = np.hypot(x_e, z_e)
            sat = sat_u | sat_q
            if all_alive:
                z_min = np.minimum(z_min, z)
                z_max = np.maximum(z_max, z)
                n_sat += sat
                if k >= k_ss:
                    se_max = np.maximum(se_max, s_e)
                    nue_max = np.maximum(nue_max, np.abs(nu_e))
                    Ue_max = np.maximum(Ue_max, np.abs(U - U_d))
                    if k > k_ss:
                        tv_u += np.abs(tau_u - prev_tau_u)
                        tv_q += np.abs(tau_q - prev_tau_q)
            else:
                z_min = np.where(alive, np.minimum(z_min, z), z_min)
                z_max = np.where(alive, np.maximum(z_max, z), z_max)
                n_sat += sat & alive
                if k >= k_ss:
                    se_max = np.where(alive, np.maximum(se_max, s_e), se_max)
                    nue_max = np.where(alive, np.maximum(nue_max, np.abs(nu_e)), nue_max)
                    Ue_max = np.where(alive, np.maximum(Ue_max, np.abs(U - U_d)), Ue_max)
                    if k > k_ss:
                        tv_u += np.where(alive, np.abs(tau_u - prev_tau_u), 0.0)
                        tv_q += np.where(alive, np.abs(tau_q - prev_tau_q), 0.0)
            prev_tau_u, prev_tau_q = tau_u, tau_q
            if traj is not None:
                row = (t, x, z, th, u, w, q, s, s_dot, x_F, z_F, nu_F, kap, x_e, z_e, nu_e,
                       nu_los, U, alpha, alpha_dot, u_d, u_d_dot, q_d, q_d_dot, tau_u, tau_q,
                       kappa_u, kappa_q, sat_u, sat_q)
                for name, value in zip(CAPTURE_COLUMNS, row):
                    traj[name][k] = value

            if k == n - 1:
                fde = np.where(alive, np.abs(z - z_F), fde)
                break
            if path.s_end is not None:  # a mission ends at its last waypoint (closed_loop)
                ended = alive & (s >= path.s_end)
                if ended.any():
                    last_k = np.where(ended, k, last_k)
                    fde = np.where(ended, np.abs(z - z_F), fde)
                    alive = alive & ~ended
                    completed = completed | ended
                    all_alive = False
            # 3. plant (Plant.step): saturate again (idempotent), RK4 with held inputs
            tu = np.minimum(np.maximum(tau_u, -plant_umax), plant_umax)
            tq = np.minimum(np.maximum(tau_q, -plant_qmax), plant_qmax)
            x1, z1, th1, u1, w1, q1 = x, z, th, u, w, q
            for i in range(substeps):
                ti = t + i * h_sub
                h2 = 0.5 * h_sub
                E1, E2, E3 = disturbance(ti), disturbance(ti + h2), disturbance(ti + h_sub)
                if i == 0:
                    k1 = deriv(th1, u1, w1, q1, tu, tq, E1, st, np.cos(th1))
                else:
                    k1 = deriv(th1, u1, w1, q1, tu, tq, E1)
                k1t = q1
                a2t, a2u, a2w, a2q = (th1 + h2 * k1t, u1 + h2 * k1[2], w1 + h2 * k1[3],
                                      q1 + h2 * k1[4])
                k2 = deriv(a2t, a2u, a2w, a2q, tu, tq, E2)
                a3t, a3u, a3w, a3q = (th1 + h2 * a2q, u1 + h2 * k2[2], w1 + h2 * k2[3],
                                      q1 + h2 * k2[4])
                k3_ = deriv(a3t, a3u, a3w, a3q, tu, tq, E2)
                a4t, a4u, a4w, a4q = (th1 + h_sub * a3q, u1 + h_sub * k3_[2],
                                      w1 + h_sub * k3_[3], q1 + h_sub * k3_[4])
                k4_ = deriv(a4t, a4u, a4w, a4q, tu, tq, E3)
                h6 = h_sub / 6.0
                x1 = x1 + h6 * (k1[0] + 2.0 * (k2[0] + k3_[0]) + k4_[0])
                z1 = z1 + h6 * (k1[1] + 2.0 * (k2[1] + k3_[1]) + k4_[1])
                th1 = th1 + h6 * (k1t + 2.0 * (a2q + a3q) + a4q)
                u1 = u1 + h6 * (k1[2] + 2.0 * (k2[2] + k3_[2]) + k4_[2])
                w1 = w1 + h6 * (k1[3] + 2.0 * (k2[3] + k3_[3]) + k4_[3])
                q1 = q1 + h6 * (k1[4] + 2.0 * (k2[4] + k3_[4]) + k4_[4])
            ok = (np.isfinite(x1) & np.isfinite(z1) & np.isfinite(th1) & np.isfinite(u1)
                  & np.isfinite(w1) & np.isfinite(q1))
            if not ok.all():  # the scalar loop stops a trial at its last finite state
                died = alive & ~ok
                last_k = np.where(died, k, last_k)
                fde = np.where(died, np.abs(z - z_F), fde)
                alive = alive & ok
                all_alive = False
                x1, z1, th1 = np.where(ok, x1, x), np.where(ok, z1, z), np.where(ok, th1, th)
                u1, w1, q1 = np.where(ok, u1, u), np.where(ok, w1, w), np.where(ok, q1, q)
            t_next = (k + 1) * dt
            step = t_next - t
            if all_alive:
                en_u += tau_u ** 2 * step
                en_q += tau_q ** 2 * step
                iae += s_e * step
            else:
                en_u += np.where(alive, tau_u ** 2 * step, 0.0)
                en_q += np.where(alive, tau_q ** 2 * step, 0.0)
                iae += np.where(alive, s_e * step, 0.0)
            x, z, th, u, w, q = x1, z1, th1, u1, w1, q1
            since += 1
            if progress is not None and since >= progress_every:
                progress(since)
                since = 0
    finally:
        np.seterr(**err)
    if progress is not None and since:
        progress(since)

    rows = last_k + 1
    t_end = last_k * dt
    span = t_end - k_ss * dt
    has_ss = last_k >= k_ss
    inf = np.inf
    metrics = {
        "s_e_max_ss": np.where(has_ss, se_max, inf),
        "nu_e_max_ss": np.where(has_ss, nue_max, inf),
        "U_e_max_ss": np.where(has_ss, Ue_max, inf),
        "final_depth_error": fde,
        "min_depth": z_min,
        "max_depth": z_max,
        "tv_tau_u_ss": np.where(span > 0, tv_u / np.where(span > 0, span, 1.0), 0.0),
        "tv_tau_q_ss": np.where(span > 0, tv_q / np.where(span > 0, span, 1.0), 0.0),
        "energy_tau_u": en_u,
        "energy_tau_q": en_q,
        "iae_s_e": iae,
        "saturated_fraction": n_sat / rows,
    }
    return BatchResult(metrics, ~alive & ~completed, t_end, law_list, t_ss, dt, traj)
