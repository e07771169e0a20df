"""The nonlinear gimbal friction loop of report Section 3.3.1, simulated in the time domain.

One gimbal axis on a limit-cycling spacecraft (report-reading.md Sec. 10.1, 10.6)::

    I theta'' = T_m + T_f                 theta: inertial boresight angle, theta* = 0
    phi = theta - theta_B                 gimbal angle relative to the spacecraft (Inductosyn)
    theta_B' = base rate (the limit-cycle rate, reversed at t = 0)
    T_f = -Tc sgn(phi')  while slipping;  |T_f| <= Ts and phi' = 0 while stuck (Karnopp)
    T_m = clip( clip( clip(-K v, P) - clip(K KI integral(v), I_lim), PI) - KT r, T_lim )
    v = E(s) e      error channel: sensor lags and the lead network (any proper filter)
    r = R(s) (phi' + (KL/KT) phi)         derived gimbal rate through its filters, with leakage

In the Inductosyn (slew) mode the error is ``phi - phi_cmd`` instead of ``theta``.  Linear
blocks are discretised exactly (zero-order hold); the gimbal uses semi-implicit Euler and
sticks whenever its relative rate would cross zero while the motor torque is below the
breakaway level.  Cases are independent and integrated side by side (batch axis first) by
one compiled loop: a numpy step over the cases axis costs ~58 us, and the default tables
need 1.7e6 steps (benchmarks/RESULTS-servo.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pads_models.analyses.servo.lti import Poly, expm, tf2ss
from pads_models.jit import njit
from pads_models.units import RAD_PER_ARCSEC


@dataclass(frozen=True)
class FrictionCase:
    """One simulated gimbal axis, SI units.  Gains are in torque units (N m per rad, N m
    per rad/s); filters are transfer functions ``(num, den)`` in s."""

    inertia_kg_m2: float
    coulomb_N_m: float
    position_gain_N_m_per_rad: float  # K
    integral_gain_per_s: float  # KI (0: no integrator)
    rate_gain_N_m_s: float  # KT (0: no gimbal rate feedback)
    error_filter: tuple[Poly, Poly] = ((1.0,), (1.0,))
    rate_filter: tuple[Poly, Poly] = ((1.0,), (1.0,))
    breakaway_N_m: float | None = None  # Ts; None: equal to the Coulomb level
    leakage_N_m_per_rad: float = 0.0  # KL (differentiator leakage, Sec. 3.3.2)
    proportional_limit_N_m: float = math.inf
    integrator_limit_N_m: float = math.inf
    pi_limit_N_m: float = math.inf  # on the PI output (P + I)
    torque_limit_N_m: float = math.inf
    base_rate_before_rad_per_s: float = 0.0  # spacecraft rate before t = 0
    base_rate_rad_per_s: float = 0.0  # ... and after (the reversal)
    initial_error_rad: float = 0.0  # star error step at t = 0 (track mode)
    relative_command_rad: float | None = None  # Inductosyn mode: drive phi to this angle
    duration_s: float = 5.0


@dataclass(frozen=True)
class FrictionRun:
    """Histories sampled every ``sample_s`` (batch axis first: ``(n_cases, n_t)``); NaN after
    a case ends or diverges."""

    time_s: np.ndarray
    error_rad: np.ndarray  # theta (track) or phi - phi_cmd (Inductosyn mode)
    relative_rate_rad_per_s: np.ndarray  # phi'
    motor_torque_N_m: np.ndarray
    stuck: np.ndarray  # gimbal locked to the spacecraft
    peak_error_rad: np.ndarray  # max |error| over the run (up to divergence)
    diverged: np.ndarray  # |error| passed the divergence limit


def _discrete(num: Poly, den: Poly, dt: float, order: int):
    """Zero-order-hold state space of num/den padded to ``order`` states: (A, B, C, D)."""
    a, b, c, d = tf2ss(num, den)
    n = len(b)  # a static gain has no state
    ad, bd = np.zeros((order, order)), np.zeros(order)
    cd = np.zeros(order)
    if n:
        block = np.zeros((n + 1, n + 1))
        block[:n, :n], block[:n, n] = a * dt, b * dt
        m = expm(block)
        ad[:n, :n], bd[:n], cd[:n] = m[:n, :n], m[:n, n], c
    return ad, bd, cd, d


def _steady_state(a, b, u):
    """Filter state holding a constant input (A x + B u = x)."""
    return np.linalg.solve(np.eye(a.shape[0]) - a, b * u)


def _order(tf):
    return len(tf[1]) - 1


class RunTooLong(ValueError):
    """A case would run longer than the allowed duration."""


def simulate(
    cases: list[FrictionCase],
    time_step_s: float = 1e-5,
    sample_s: float = 1e-3,
    divergence_rad: float = 5000.0 * RAD_PER_ARCSEC,
    max_duration_s: float = math.inf,
) -> FrictionRun:
    """Integrate every case from its steady state before t = 0 (a case diverges when its
    error passes ``divergence_rad`` beyond its initial step).

    Before t = 0 the gimbal tracks (theta' = 0) on a spacecraft turning at
    ``base_rate_before``, the integrator holding the friction and rate-feedback torques;
    at t = 0 the spacecraft rate becomes ``base_rate`` (and the error steps by
    ``initial_error``).  In the Inductosyn mode the gimbal starts at rest relative to the
    spacecraft with ``phi_cmd`` as a step command.  Raises RunTooLong past
    ``max_duration_s``."""
    longest = max(c.duration_s for c in cases)
    if longest > max_duration_s:
        raise RunTooLong(
            f"a friction run needs {longest:.0f} s of simulated time, more than "
            f"the {max_duration_s:g} s allowed"
        )
    n = len(cases)
    every = max(1, round(sample_s / time_step_s))
    steps = np.array([round(c.duration_s / time_step_s) for c in cases], dtype=np.int64)
    n_rec = int(steps.max()) // every + 1
    me = max(max(_order(c.error_filter) for c in cases), 1)
    mr = max(max(_order(c.rate_filter) for c in cases), 1)
    ea, eb, ec = np.zeros((n, me, me)), np.zeros((n, me)), np.zeros((n, me))
    ra, rb, rc = np.zeros((n, mr, mr)), np.zeros((n, mr)), np.zeros((n, mr))
    ed, rd = np.zeros(n), np.zeros(n)
    xr0 = np.zeros((n, mr))
    par = np.zeros((n, 14))
    state0 = np.zeros((n, 4))  # theta, theta', phi, integrator torque
    relative = np.zeros(n, dtype=np.bool_)
    for i, c in enumerate(cases):
        ea[i], eb[i], ec[i], ed[i] = _discrete(*c.error_filter, time_step_s, me)
        ra[i], rb[i], rc[i], rd[i] = _discrete(*c.rate_filter, time_step_s, mr)
        relative[i] = c.relative_command_rad is not None
        kt = c.rate_gain_N_m_s
        ts = c.coulomb_N_m if c.breakaway_N_m is None else c.breakaway_N_m
        par[i] = [
            c.inertia_kg_m2,
            c.coulomb_N_m,
            ts,
            c.position_gain_N_m_per_rad,
            c.integral_gain_per_s,
            kt,
            c.leakage_N_m_per_rad / kt if kt else 0.0,
            c.proportional_limit_N_m,
            c.integrator_limit_N_m,
            c.pi_limit_N_m,
            c.torque_limit_N_m,
            c.base_rate_rad_per_s,
            c.relative_command_rad or 0.0,
            divergence_rad + abs(c.initial_error_rad) + abs(c.relative_command_rad or 0.0),
        ]
        if relative[i]:
            omega0 = c.base_rate_before_rad_per_s  # at rest on the spacecraft
            hold = 0.0
        else:
            omega0 = 0.0  # inertially fixed: tracking
            rel0 = -c.base_rate_before_rad_per_s
            hold = (c.coulomb_N_m * np.sign(rel0) + kt * rel0) if rel0 else 0.0
            xr0[i] = _steady_state(ra[i], rb[i], rel0)
        state0[i] = [
            c.initial_error_rad,
            omega0,
            0.0,
            np.clip(hold, -c.integrator_limit_N_m, c.integrator_limit_N_m),
        ]
    rec = np.full((4, n, n_rec), np.nan)
    peak = np.zeros(n)
    diverged = np.zeros(n, dtype=np.bool_)
    _integrate(
        time_step_s,
        steps,
        every,
        par,
        relative,
        state0,
        ea,
        eb,
        ec,
        ed,
        ra,
        rb,
        rc,
        rd,
        xr0,
        rec,
        peak,
        diverged,
    )
    return FrictionRun(
        time_s=np.arange(n_rec) * every * time_step_s,
        error_rad=rec[0],
        relative_rate_rad_per_s=rec[1],
        motor_torque_N_m=rec[2],
        stuck=rec[3] == 1.0,
        peak_error_rad=peak,
        diverged=diverged,
    )


@njit
def _clip(x, limit):
    return min(max(x, -limit), limit)


@njit(
    signature=(
        "f8, i8[:], i8, f8[:,:], b1[:], f8[:,:], f8[:,:,:], f8[:,:], f8[:,:], f8[:], "
        "f8[:,:,:], f8[:,:], f8[:,:], f8[:], f8[:,:], out f8[:,:,:], out f8[:], out b1[:]"
    )
)
def _integrate(
    dt,
    steps,
    every,
    par,
    relative,
    state0,
    ea,
    eb,
    ec,
    ed,
    ra,
    rb,
    rc,
    rd,
    xr0,
    rec,
    peak,
    diverged,
):
    n, me = eb.shape
    mr = rb.shape[1]
    for i in range(n):
        (inertia, tc, ts, k, ki, kt, kl_kt, p_lim, i_lim, pi_lim, t_lim, base, cmd, divergence) = (
            par[i]
        )
        theta, omega, phi, z = state0[i]
        # The case's filters copied and its peak kept in a local: nothing the loop reads can
        # alias the records it writes, so it need not reload them each step (the default
        # tables: 0.17 to 0.13 s; the same bits).
        eai, ebi, eci, edi = ea[i].copy(), eb[i].copy(), ec[i].copy(), ed[i]
        rai, rbi, rci, rdi = ra[i].copy(), rb[i].copy(), rc[i].copy(), rd[i]
        inductosyn = relative[i]
        xe, xe_new = np.zeros(me), np.zeros(me)
        xr, xr_new = xr0[i].copy(), np.zeros(mr)
        top = peak[i]
        stuck = False
        j = 0  # the next record; a counter, not step % every (an integer divide a step)
        for step in range(steps[i] + 1):
            e = phi - cmd if inductosyn else theta
            if abs(e) > divergence:
                diverged[i] = True
                break
            top = max(top, abs(e))
            v = edi * e
            for a in range(me):
                v += eci[a] * xe[a]
            for a in range(me):
                acc = ebi[a] * e
                for b in range(me):
                    acc += eai[a, b] * xe[b]
                xe_new[a] = acc
            xe, xe_new = xe_new, xe
            rel = omega - base
            u = rel + kl_kt * phi
            r = rdi * u
            for a in range(mr):
                r += rci[a] * xr[a]
            for a in range(mr):
                acc = rbi[a] * u
                for b in range(mr):
                    acc += rai[a, b] * xr[b]
                xr_new[a] = acc
            xr, xr_new = xr_new, xr
            tm = _clip(_clip(_clip(-k * v, p_lim) + z, pi_lim) - kt * r, t_lim)
            z = _clip(z - k * ki * v * dt, i_lim)
            if step == j * every:
                rec[0, i, j], rec[1, i, j], rec[2, i, j] = e, rel, tm
                rec[3, i, j] = 1.0 if stuck else 0.0
                j += 1
            if stuck:
                if abs(tm) > ts:  # breakaway
                    stuck = False
                    omega += dt * (tm - tc * math.copysign(1.0, tm)) / inertia
            else:
                direction = math.copysign(1.0, rel) if rel != 0.0 else math.copysign(1.0, tm)
                new = omega + dt * (tm - tc * direction) / inertia
                if (new - base) * direction <= 0.0 and abs(tm) <= ts:
                    stuck = True  # relative rate reaches zero: lock
                    omega = base
                else:
                    omega = new
            theta += omega * dt
            phi += (omega - base) * dt
        peak[i] = top
