"""Rate-derivation anomalies of report Section 3.3.2 (report-reading.md Sec. 10.7).

The gimbal rate is derived by differentiating and demodulating the multispeed Inductosyn
signal.  Three imperfections, none of which degrades the loop noticeably:

* differentiator leakage: D(s) = (s + KL/KT)/(...): a weak spring KL between gimbal and
  spacecraft; the report's KL/KT = 0.0002 rad/s gives KL = 0.01 ft-lb/rad at KT = 50, and
  Figure 3-11 shows the friction transient with 0.01, 0.1 and 1 ft-lb/rad;
* carrier-modulation ripple: the worst-case 50 % duty cycle is a square wave of one quadrant
  (0.35 deg) peak to peak at about 20 kHz (~120,000 rad/s), attenuated by the rate loop
  (50/w) and a third-order 3000 rad/s roll-off ((3000/w)^3) to about -160 dB;
* voltage spikes at resolver quadrant transitions: the rectified rate carries an error pulse
  of area 2 theta_r' n/wf (n filter poles at wf), which moves the gimbal by that area:
  4.8 arcsec at 1 deg/s, 1.1 arcsec when torque-limited, 0.19 arcsec at the 0.04 deg/s
  limit-cycle rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from pads_models.analyses.servo.friction import FrictionRun, simulate
from pads_models.analyses.servo.loop import Gains, LoopModel, Simulation, reversal_case


@dataclass(frozen=True)
class LeakageStudy:
    """Friction transients with differentiator leakage (Figure 3-11)."""

    leakages_N_m_per_rad: tuple[float, ...]
    corner_rad_per_s: tuple[float, ...]  # KL/KT, to compare with wn
    peak_error_rad: tuple[float, ...]
    max_difference_rad: tuple[float, ...]  # largest |e - e(no leakage)| over the run
    run: FrictionRun  # case 0 is the leak-free reference


def leakage_study(
    gains: Gains,
    inertia_kg_m2: float,
    coulomb_N_m: float,
    base_rate_rad_per_s: float,
    leakages_N_m_per_rad: list[float],
    duration_s: float,
    model: LoopModel,
    sim: Simulation,
) -> LeakageStudy:
    """The friction-reversal transient without leakage and with each leakage gain."""
    cases = [
        replace(
            reversal_case(gains, inertia_kg_m2, coulomb_N_m, base_rate_rad_per_s, model, sim, kl),
            duration_s=duration_s,
        )
        for kl in [0.0, *leakages_N_m_per_rad]
    ]
    run = simulate(cases, sim.time_step_s, sim.sample_s, sim.divergence_rad, sim.max_duration_s)
    e = run.error_rad
    diff = [float(abs(e[i] - e[0]).max()) for i in range(1, len(cases))]
    return LeakageStudy(
        tuple(leakages_N_m_per_rad),
        tuple(kl / gains.rate_gain_N_m_s for kl in leakages_N_m_per_rad),
        tuple(float(p) for p in run.peak_error_rad[1:]),
        tuple(diff),
        run,
    )


@dataclass(frozen=True)
class Ripple:
    """Carrier-ripple jitter (Sec. 3.3.2)."""

    fundamental_rad: float  # amplitude of the square wave's fundamental
    attenuation_db: float
    jitter_rad: float


def carrier_ripple(
    quadrant_rad: float,
    frequency_rad_per_s: float,
    loop_gain_rad_per_s: float = 50.0,
    filter_rad_per_s: float = 3000.0,
    filter_order: int = 3,
) -> Ripple:
    """Worst case (50 % duty): a square wave of one quadrant peak to peak, fundamental
    (4/pi)(quadrant/2), through |T(jw)| = (gain/w) (wf/w)^order."""
    fundamental = 4.0 / math.pi * quadrant_rad / 2.0
    w = frequency_rad_per_s
    gain = loop_gain_rad_per_s / w * (filter_rad_per_s / w) ** filter_order
    return Ripple(fundamental, 20.0 * math.log10(gain), fundamental * gain)


@dataclass(frozen=True)
class Spikes:
    """Quadrant-transition spikes (Sec. 3.3.2)."""

    pulse_time_s: float  # error-pulse area per unit rate: 2 n / wf
    velocity_kick_ratio: float  # d theta_r' / theta_r' = (KT/I) 2 n / wf
    displacement_rad: float  # at the slew rate, unsaturated
    max_velocity_kick_rad_per_s: float  # torque-limited
    max_displacement_rad: float
    steady_displacement_rad: float  # at the limit-cycle rate


def quadrant_spikes(
    rate_rad_per_s: float,
    steady_rate_rad_per_s: float,
    rate_gain_N_m_s: float,
    inertia_kg_m2: float,
    net_torque_N_m: float,
    filter_rad_per_s: float = 3000.0,
    filter_poles: int = 2,
) -> Spikes:
    """At a transition the unrectified rate steps by 2 theta_r' and the rectifier flips at
    once: the error pulse has area 2 theta_r' (n/wf).  Its torque impulse KT * area kicks
    the velocity, which the rate loop removes with time constant I/KT, so the gimbal moves
    by the area itself; with the torque limited to T the kick is at most (2n/wf)(T/I)."""
    pulse = 2.0 * filter_poles / filter_rad_per_s
    tau = inertia_kg_m2 / rate_gain_N_m_s
    kick_max = pulse * net_torque_N_m / inertia_kg_m2
    return Spikes(
        pulse,
        pulse / tau,
        rate_rad_per_s * pulse,
        kick_max,
        kick_max * tau,
        steady_rate_rad_per_s * pulse,
    )
