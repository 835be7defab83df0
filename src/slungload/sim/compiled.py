"""The closed loop compiled with numba: plant RK4, eight PID / fuzzy-PID channels, checks.

This is the fast twin of :func:`slungload.sim.simulator.run_closed_loop` driving a
:class:`~slungload.control.cascade.CascadeController` built by
:mod:`slungload.sim.build`. It runs the same arithmetic in the same order, so the
two give the same trajectories to round-off (``tests/integration/test_compiled.py``
checks 1e-9). The Python path stays the readable reference; this one is what
:func:`slungload.simulate` uses by default (``simulation.engine = "compiled"``).

Supported: what scenarios express (RK4 plant, constant wind, the five trajectory
kinds, PID or fuzzy PID on each channel with measured rates, one shared tuner).
The first call compiles (cached on disk across processes by numba).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from slungload.control.cascade import CHANNELS
from slungload.fuzzy.compiled import evaluate_packed
from slungload.fuzzy.table import cached_table, table_lookup
from slungload.sim.scenario import Scenario
from slungload.sim.simulator import SIGNAL_NAMES, ExitStatus, RunRecord, SafetyLimits, _check_state

N_SIGNALS = len(SIGNAL_NAMES)
TRAJECTORY_CODES = {"helix": 0, "hover": 1, "step": 2, "figure8": 3, "waypoints": 4}
STATUS_BY_CODE = {
    0: ExitStatus.COMPLETED,
    1: ExitStatus.DIVERGED,
    2: ExitStatus.SINGULAR_SWING,
    3: ExitStatus.SLACK_CABLE,
}
_CH_X, _CH_Y, _CH_Z, _CH_PHI, _CH_THETA, _CH_PSI, _CH_ALPHA, _CH_BETA = range(8)


@njit(cache=True)
def _reference(kind, par, pts, t, out):
    """Write [pos(3), vel(3), acc(3), yaw, yaw_rate, yaw_acc] of the trajectory at t into out."""
    for i in range(12):
        out[i] = 0.0
    if kind == 0:  # helix: radius, omega, climb_rate, z0, yaw_amplitude, yaw_omega
        r, w, c, z0, a, wy = par[0], par[1], par[2], par[3], par[4], par[5]
        cw, sw = math.cos(w * t), math.sin(w * t)
        cy, sy = math.cos(wy * t), math.sin(wy * t)
        out[0], out[1], out[2] = r * cw, r * sw, z0 + c * t
        out[3], out[4], out[5] = -r * w * sw, r * w * cw, c
        out[6], out[7], out[8] = -r * w * w * cw, -r * w * w * sw, 0.0
        out[9], out[10], out[11] = a * cy, -a * wy * sy, -a * wy * wy * cy
    elif kind == 1:  # hover: x, y, z, yaw
        out[0], out[1], out[2], out[9] = par[0], par[1], par[2], par[3]
    elif kind == 2:  # step: start(3), end(3), t_step, yaw
        off = 3 if t >= par[6] else 0
        out[0], out[1], out[2] = par[off], par[off + 1], par[off + 2]
        out[9] = par[7]
    elif kind == 3:  # figure8: amplitude, omega, height, cx, cy, yaw
        a, w = par[0], par[1]
        s1, c1 = math.sin(w * t), math.cos(w * t)
        s2, c2 = math.sin(2 * w * t), math.cos(2 * w * t)
        out[0], out[1], out[2] = par[3] + a * s1, par[4] + 0.5 * a * s2, par[2]
        out[3], out[4] = a * w * c1, a * w * c2
        out[6], out[7] = -a * w * w * s1, -2.0 * a * w * w * s2
        out[9] = par[5]
    else:  # waypoints: segment_time, yaw; pts (n, 3)
        T = par[0]
        out[9] = par[1]
        n = pts.shape[0]
        k = int(t // T) if t > 0 else 0
        if k >= n - 1:
            out[0], out[1], out[2] = pts[n - 1, 0], pts[n - 1, 1], pts[n - 1, 2]
        else:
            s = (t - k * T) / T
            h = s**3 * (10 - 15 * s + 6 * s * s)
            hd = 30 * s * s * (1 - s) ** 2 / T
            hdd = 60 * s * (1 - s) * (1 - 2 * s) / (T * T)
            for i in range(3):
                d = pts[k + 1, i] - pts[k, i]
                out[i] = pts[k, i] + h * d
                out[3 + i] = hd * d
                out[6 + i] = hdd * d


@njit(cache=True)
def _translational(p, a, b, ad, bd, Fx, Fy, Fz, fx, fy, fz, out):
    """Same arithmetic as slungload.model.dynamics.translational_accelerations."""
    M, m, l, g = p[0], p[1], p[2], p[7]
    sa, ca = math.sin(a), math.cos(a)
    sb, cb = math.sin(b), math.cos(b)
    Gx, Gy, Gz = Fx / M - fx / m, Fy / M - fy / m, Fz / M - fz / m
    G_a = -ca * Gy + sa * Gz
    G_b = cb * Gx + sa * sb * Gy + ca * sb * Gz
    alphadd = 2.0 * (sb / cb) * ad * bd - G_a / (l * cb)
    betadd = -sb * cb * ad * ad - G_b / l
    a2 = ad * ad
    b2 = bd * bd
    ab = ad * bd
    nxdd = cb * betadd - sb * b2
    nydd = -ca * cb * alphadd + sa * sb * betadd + sa * cb * (a2 + b2) + 2.0 * ca * sb * ab
    nzdd = sa * cb * alphadd + ca * sb * betadd + ca * cb * (a2 + b2) - 2.0 * sa * sb * ab
    Mt = M + m
    out[0] = (Fx + fx - m * l * nxdd) / Mt
    out[1] = (Fy + fy - m * l * nydd) / Mt
    out[2] = (Fz + fz - m * l * nzdd) / Mt - g
    out[3] = alphadd
    out[4] = betadd
    G_n = sb * Gx - sa * cb * Gy - ca * cb * Gz
    out[5] = (M * m / Mt) * (l * (cb * cb * a2 + b2) - G_n)


@njit(cache=True)
def _thrust(U1, phi, theta, psi, out):
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    cpsi, spsi = math.cos(psi), math.sin(psi)
    out[0] = U1 * (cphi * sth * cpsi + sphi * spsi)
    out[1] = U1 * (cphi * sth * spsi - sphi * cpsi)
    out[2] = U1 * cphi * cth


@njit(cache=True)
def _rhs(p, u, wind, s, dx, tw, acc):
    _thrust(u[0], s[3], s[4], s[5], tw)
    _translational(
        p, s[6], s[7], s[14], s[15],
        tw[0] + wind[0], tw[1] + wind[1], tw[2] + wind[2], wind[3], wind[4], wind[5], acc,
    )  # fmt: skip
    L, Ix, Iy, Iz = p[3], p[4], p[5], p[6]
    pd, qd, rd = s[11], s[12], s[13]
    for i in range(8):
        dx[i] = s[8 + i]
    dx[8] = acc[0]
    dx[9] = acc[1]
    dx[10] = acc[2]
    dx[11] = (L * u[1] + qd * rd * (Iy - Iz)) / Ix
    dx[12] = (L * u[2] + pd * rd * (Iz - Ix)) / Iy
    dx[13] = (L * u[3] + pd * qd * (Ix - Iy)) / Iz
    dx[14] = acc[3]
    dx[15] = acc[4]


@njit(cache=True)
def _rk4(p, u, wind, x, dt, k1, k2, k3, k4, tmp, tw, acc):
    _rhs(p, u, wind, x, k1, tw, acc)
    for i in range(16):
        tmp[i] = x[i] + (0.5 * dt) * k1[i]
    _rhs(p, u, wind, tmp, k2, tw, acc)
    for i in range(16):
        tmp[i] = x[i] + (0.5 * dt) * k2[i]
    _rhs(p, u, wind, tmp, k3, tw, acc)
    for i in range(16):
        tmp[i] = x[i] + dt * k3[i]
    _rhs(p, u, wind, tmp, k4, tw, acc)
    for i in range(16):
        x[i] = x[i] + (dt / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True)
def _channel(c, r, y, dt, rdot, ydot, chp):
    """One PID / fuzzy-PID step of channel c; same arithmetic as control.pid / fuzzy_pid.

    ``chp`` bundles the channels' settings and state (see ``closed_loop``).
    """
    kind, g0, scale, ke, kec, lim, packed, e_rng, integ, gains, dk, use_table, tab, tab_geo = chp
    e = r - y
    de = rdot - ydot
    kp, ki, kd = g0[c, 0], g0[c, 1], g0[c, 2]
    if kind[c] == 1:
        eq = min(max(ke[c] * e, e_rng[0]), e_rng[1])
        ecq = min(max(kec[c] * de, e_rng[2]), e_rng[3])
        if use_table:
            table_lookup(tab, tab_geo[0], tab_geo[1], tab_geo[2], tab_geo[3], eq, ecq, dk)
        else:
            evaluate_packed(packed, eq, ecq, dk)
        kp = max(kp + scale[c, 0] * dk[0], 0.0)
        ki = max(ki + scale[c, 1] * dk[1], 0.0)
        kd = max(kd + scale[c, 2] * dk[2], 0.0)
    gains[c, 0], gains[c, 1], gains[c, 2] = kp, ki, kd
    p = kp * e
    d = kd * de
    inc = ki * e * dt
    i_lo, i_hi, u_lo, u_hi = lim[c, 0], lim[c, 1], lim[c, 2], lim[c, 3]
    cand = min(max(integ[c] + inc, i_lo), i_hi)
    u_free = p + cand + d
    if (u_free > u_hi and inc > 0.0) or (u_free < u_lo and inc < 0.0):
        cand = min(max(integ[c], i_lo), i_hi)
    integ[c] = cand
    return min(max(p + cand + d, u_lo), u_hi)


@njit(cache=True)
def closed_loop(
    p, x0, n_control, steps_per_control, dt, control_period, outer_every, outer_period,
    veh, lim_air, swing_enabled, kind, g0, scale, ke, kec, lim, packed, e_rng,
    traj_kind, traj_par, traj_pts, wind, safety, data,
    has_gust, gusts, has_noise, noise, motor_decay, hover_thrust, use_table, tab, tab_geo,
):  # fmt: skip
    """Run the loop, writing rows of ``data``; return (rows written, status code)."""
    x = x0.copy()
    y = x0.copy()
    u = np.zeros(4)
    u_act = np.zeros(4)
    u_act[0] = hover_thrust
    lag = motor_decay > 0.0
    wk = wind.copy()
    integ = np.zeros(8)
    gains = g0.copy()
    dk = np.zeros(3)
    chp = (kind, g0, scale, ke, kec, lim, packed, e_rng, integ, gains, dk, use_table, tab, tab_geo)
    outs = np.zeros(8)
    ref = np.zeros(12)
    k1 = np.empty(16)
    k2 = np.empty(16)
    k3 = np.empty(16)
    k4 = np.empty(16)
    tmp = np.empty(16)
    tw = np.empty(3)
    acc = np.empty(6)
    mt, g, L, Ix, Iy, Iz = veh[0], veh[1], veh[2], veh[3], veh[4], veh[5]
    thrust_max, tilt_max, moment_max = lim_air[0], lim_air[1], lim_air[2]
    u_max = moment_max / L
    fx = fy = fz = 0.0
    u1 = 0.0
    phi_d = theta_d = psi_d = 0.0
    beta_max, attitude_max, pos_err_max, stop_on_slack = safety[0], safety[1], safety[2], safety[3]
    rate_max = safety[4]
    dt_in = control_period
    status = 0
    n_rec = 0
    for k in range(n_control + 1):
        t = k * control_period
        _reference(traj_kind, traj_par, traj_pts, t, ref)
        for i in range(16):
            y[i] = x[i] + noise[k, i] if has_noise else x[i]
        for i in range(6):
            wk[i] = wind[i] + gusts[k, i] if has_gust else wind[i]
        # ---- controller (CascadeController.update) ----
        if k % outer_every == 0:
            ax = _channel(_CH_X, ref[0], y[0], outer_period, ref[3], y[8], chp)
            ay = _channel(_CH_Y, ref[1], y[1], outer_period, ref[4], y[9], chp)
            az = _channel(_CH_Z, ref[2], y[2], outer_period, ref[5], y[10], chp)
            if swing_enabled:
                ua = _channel(_CH_ALPHA, 0.0, y[6], outer_period, 0.0, y[14], chp)
                ub = _channel(_CH_BETA, 0.0, y[7], outer_period, 0.0, y[15], chp)
            else:
                ua = 0.0
                ub = 0.0
            outs[0], outs[1], outs[2], outs[6], outs[7] = ax, ay, az, ua, ub
            fx = mt * (ref[6] + ax - ub)
            fy = mt * (ref[7] + ay + ua)
            fz = mt * (ref[8] + g + az)
            fz = min(max(fz, 1e-6 * mt * g), thrust_max)
            h = math.hypot(fx, fy)
            h_max = min(fz * math.tan(tilt_max), math.sqrt(max(thrust_max**2 - fz * fz, 0.0)))
            if h > h_max:
                fx, fy = fx * h_max / h, fy * h_max / h
            u1 = math.sqrt(fx * fx + fy * fy + fz * fz)
            cpsi, spsi = math.cos(y[5]), math.sin(y[5])
            phi_d = math.asin(max(-1.0, min(1.0, (fx * spsi - fy * cpsi) / u1)))
            theta_d = math.atan2(fx * cpsi + fy * spsi, fz)
            psi_d = ref[9]
        pr, qr, rr = y[11], y[12], y[13]
        a_phi = _channel(_CH_PHI, phi_d, y[3], dt_in, 0.0, pr, chp)
        a_theta = _channel(_CH_THETA, theta_d, y[4], dt_in, 0.0, qr, chp)
        a_psi = _channel(_CH_PSI, psi_d, y[5], dt_in, ref[10], rr, chp)
        outs[3], outs[4], outs[5] = a_phi, a_theta, a_psi
        u2 = (Ix * a_phi - qr * rr * (Iy - Iz)) / L
        u3 = (Iy * a_theta - pr * rr * (Iz - Ix)) / L
        u4 = (Iz * (ref[11] + a_psi) - pr * qr * (Ix - Iy)) / L
        u[0] = u1
        u[1] = min(max(u2, -u_max), u_max)
        u[2] = min(max(u3, -u_max), u_max)
        u[3] = min(max(u4, -u_max), u_max)
        # ---- record (run_closed_loop) ----
        _thrust(u_act[0] if lag else u[0], x[3], x[4], x[5], tw)
        _translational(
            p, x[6], x[7], x[14], x[15],
            tw[0] + wk[0], tw[1] + wk[1], tw[2] + wk[2], wk[3], wk[4], wk[5], acc,
        )  # fmt: skip
        tension = acc[5]
        row = data[k]
        for i in range(16):
            row[i] = x[i]
        row[16], row[17], row[18] = ref[0], ref[1], ref[2]
        row[19], row[20], row[21] = ref[3], ref[4], ref[5]
        row[22] = ref[9]
        for i in range(4):
            row[23 + i] = u[i]
        for i in range(8):
            row[27 + i] = outs[i]
            row[35 + 3 * i] = gains[i, 0]
            row[36 + 3 * i] = gains[i, 1]
            row[37 + 3 * i] = gains[i, 2]
        row[59] = tension
        sa, ca, sb, cb = math.sin(x[6]), math.cos(x[6]), math.sin(x[7]), math.cos(x[7])
        row[60] = x[0] + p[2] * sb
        row[61] = x[1] - p[2] * sa * cb
        row[62] = x[2] - p[2] * ca * cb
        n_rec = k + 1
        if tension <= 0.0 and stop_on_slack > 0.0:
            status = 3
            break
        if k == n_control:
            break
        for _ in range(steps_per_control):
            if lag:
                for i in range(4):
                    u_act[i] = u[i] + (u_act[i] - u[i]) * motor_decay
                _rk4(p, u_act, wk, x, dt, k1, k2, k3, k4, tmp, tw, acc)
            else:
                _rk4(p, u, wk, x, dt, k1, k2, k3, k4, tmp, tw, acc)
        # ---- checks (simulator._check_state) ----
        bad = 0
        for i in range(16):
            if not math.isfinite(x[i]):
                bad = 1
        if bad == 0 and abs(x[7]) > beta_max:
            bad = 2
        if bad == 0 and (abs(x[3]) > attitude_max or abs(x[4]) > attitude_max):
            bad = 1
        if bad == 0:
            for i in range(11, 16):
                if abs(x[i]) > rate_max:
                    bad = 1
        if bad == 0:
            _reference(traj_kind, traj_par, traj_pts, t + control_period, ref)
            dxp, dyp, dzp = ref[0] - x[0], ref[1] - x[1], ref[2] - x[2]
            if math.sqrt(dxp * dxp + dyp * dyp + dzp * dzp) > pos_err_max:
                bad = 1
        if bad != 0:
            status = bad
            for i in range(16):
                data[k + 1, i] = x[i]
            n_rec = k + 2
            break
    return n_rec, status


def _trajectory_arrays(scenario: Scenario) -> tuple[int, NDArray, NDArray]:
    tr = scenario.trajectory
    pts = np.zeros((1, 3))
    if tr.kind == "helix":
        par = [tr.radius, tr.omega, tr.climb_rate, tr.z0, tr.yaw_amplitude, tr.yaw_omega]
    elif tr.kind == "hover":
        par = [*tr.position, tr.yaw]
    elif tr.kind == "step":
        par = [*tr.start, *tr.end, tr.t_step, tr.yaw]
    elif tr.kind == "figure8":
        par = [tr.amplitude, tr.omega, tr.height, *tr.center, tr.yaw]
    else:
        par = [tr.segment_time, tr.yaw]
        pts = np.asarray(tr.points, dtype=float).reshape(-1, 3)
    return TRAJECTORY_CODES[tr.kind], np.asarray(par, dtype=float), np.ascontiguousarray(pts)


def _slack_intervals(t: NDArray, tension: NDArray) -> list[tuple[float, float]]:
    """Intervals where tension <= 0, closed at the first sample that is not (as the reference)."""
    out: list[tuple[float, float]] = []
    start = None
    for ti, ten in zip(t.tolist(), tension.tolist(), strict=True):
        if ten <= 0.0:
            if start is None:
                start = ti
        elif start is not None:
            out.append((start, ti))
            start = None
    if start is not None:
        out.append((start, float(t[-1])))
    return out


def run_compiled(scenario: Scenario) -> RunRecord:
    """Run ``scenario`` with the compiled loop; same :class:`RunRecord` as the reference path."""
    from slungload.sim.build import build_run, load_tuner

    setup = build_run(scenario)  # validates and builds exactly what the reference path uses
    ctrl = scenario.controller
    cascade = setup.controller
    cfg = cascade.config
    p = setup.params
    plant = np.array([p.M, p.m, p.l, p.L, p.Ix, p.Iy, p.Iz, p.g])
    v, la = cfg.vehicle, cfg.limits
    veh = np.array([v.total_mass, v.g, v.L, v.Ix, v.Iy, v.Iz])
    lim_air = np.array([la.thrust_max, la.tilt_max, la.moment_max])
    kind = np.array([int(ctrl.channel_kind(c) == "fuzzy-pid") for c in CHANNELS], dtype=np.int64)
    chs = [getattr(ctrl, c) for c in CHANNELS]
    g0 = np.array([[c.kp, c.ki, c.kd] for c in chs], dtype=float)
    scale = np.array([[c.scale_kp, c.scale_ki, c.scale_kd] for c in chs], dtype=float)
    ke = np.array([c.ke for c in chs], dtype=float)
    kec = np.array([c.kec for c in chs], dtype=float)
    lim = np.array(
        [[-c.integral_limit, c.integral_limit, -c.output_limit, c.output_limit] for c in chs]
    )
    tuner = load_tuner(scenario.tuner_path())
    packed = tuner.compiled()
    (e_lo, e_hi), (ec_lo, ec_hi) = tuner.input_universes
    use_table = scenario.simulation.fuzzy_inference == "table" and bool(kind.any())
    if use_table:
        table = cached_table(tuner)
        tab = table.values
        tab_geo = np.array([table.lo[0], table.lo[1], table.step[0], table.step[1]])
    else:
        tab = np.zeros((3, 2, 2))
        tab_geo = np.array([0.0, 0.0, 1.0, 1.0])
    e_rng = np.array([e_lo, e_hi, ec_lo, ec_hi], dtype=float)
    tk, tpar, tpts = _trajectory_arrays(scenario)
    dist = scenario.disturbance
    wind = np.array([*dist.wind_force_uav, *dist.wind_force_load], dtype=float)
    has_gust = setup.gusts is not None
    gusts = setup.gusts if has_gust else np.zeros((1, 6))
    has_noise = setup.sensor_noise is not None
    noise = setup.sensor_noise if has_noise else np.zeros((1, 16))
    tau = setup.motor_time_constant
    motor_decay = math.exp(-setup.dt / tau) if tau > 0 else 0.0
    s: SafetyLimits = setup.safety
    safety = np.array(
        [
            s.beta_max,
            s.attitude_max,
            s.position_error_max,
            1.0 if s.stop_on_slack else 0.0,
            s.rate_max,
        ]
    )
    steps = round(setup.control_period / setup.dt)
    n_control = round(setup.duration / setup.control_period)
    data = np.full((n_control + 1, N_SIGNALS), np.nan)
    n_rec, code = closed_loop(
        plant, setup.x0.astype(float), n_control, steps, setup.dt, setup.control_period,
        cfg.outer_every, cfg.outer_period, veh, lim_air, cfg.swing_enabled, kind, g0, scale,
        ke, kec, lim, packed, e_rng, tk, tpar, tpts, wind, safety, data,
        has_gust, gusts, has_noise, noise, motor_decay, p.hover_thrust, use_table, tab, tab_geo,
    )  # fmt: skip
    times = np.arange(n_control + 1) * setup.control_period
    t = times[:n_rec].copy()
    data = data[:n_rec].copy()
    status = STATUS_BY_CODE[int(code)]
    reason = ""
    if status is ExitStatus.SLACK_CABLE:
        reason = f"cable went slack (tension {data[-1, 59]:.3g} N) at t = {t[-1]:.3f} s"
    elif status is not ExitStatus.COMPLETED:
        bad = _check_state(float(t[-1]), data[-1, :16], setup.trajectory, s)
        reason = bad[1] if bad is not None else f"stopped at t = {t[-1]:.3f} s"
    return RunRecord(t, data, status, reason, _slack_intervals(t, data[:, 59]))
