"""The ``pads-system/1`` schema: the hardware and vehicle of one design, declared once.

A system's sections are the simulation study's hardware sections (``vehicle``, ``gyro``,
``tracker``, ``flight``), validated by the same specs, with the few values only the error
budget reads (Tables 3-2 to 3-4) added to them, and the sections the other analyses read:
``sensor_electronics`` and ``reference_block`` (Table 3-3, Sec. 2.3.4), ``processor`` (the
flight computer of Sec. 2.3.5, as ``pads-flight-software/1`` describes it) and ``gimbal``
(the star tracker's gimbal servo hardware of Sec. 3.3).  Every value has the report's value
as default (docs/systems.md lists each with its reference).
"""

from __future__ import annotations

import math

from pydantic import Field

from pads_models.units import ARCSEC_PER_RAD, parse_quantity

from . import flight_software, servo, simulation
from .common import Between, Quantity, StrictModel

ErrorAngle, ErrorRate = simulation.ErrorAngle, simulation.ErrorRate
ARCSEC = 1.0 / ARCSEC_PER_RAD


class SystemGyroSpec(simulation.GyroSpec):
    """The Gyro Reference Assembly (Sec. 2.3.3; Table 3-6 truth), with Table 3-4's random
    drift, which only the budget reads."""

    random_drift: ErrorRate = math.radians(0.003) / 3600.0  # Table 3-4


class SystemTrackerSpec(simulation.TrackerSpec):
    """The Star Tracker Assembly (Sec. 2.3.1; Table 3-6 truth) with the components of Table
    3-2 that only the budget reads: the SSU bias stability's two parts and the SGU's
    thermo-mechanical stability."""

    electronic_bias: ErrorAngle = 0.14 * ARCSEC  # Table 3-2 (SSU bias stability)
    thermomechanical_bias: ErrorAngle = 0.46 * ARCSEC  # Table 3-2 (SSU bias stability)
    stress_relaxation: ErrorAngle = 0.2 * ARCSEC  # Table 3-2 (SGU thermo-mechanical)
    thermal_shifts: ErrorAngle = 0.2 * ARCSEC  # Table 3-2 (SGU thermo-mechanical)


class SensorElectronicsSpec(StrictModel):
    """The Sensor Electronics Assembly (Sec. 2.3.2; Table 3-3), 1 sigma per axis."""

    zero_crossing: ErrorAngle = 0.13 * ARCSEC
    logic_phase: ErrorAngle = 0.4 * ARCSEC
    excitation_harmonics: ErrorAngle = 0.27 * ARCSEC
    cross_coupling: ErrorAngle = 0.27 * ARCSEC
    gain_unbalance: ErrorAngle = 0.13 * ARCSEC
    a_phi: ErrorAngle = 0.13 * ARCSEC
    lsb: ErrorAngle = 0.3 * ARCSEC  # the resolution's least significant bit
    resolution: ErrorAngle = 0.08 * ARCSEC  # Table 3-3's sigma of it (0.3/sqrt(12) = 0.087)


class ReferenceBlockSpec(StrictModel):
    """The reference block (Sec. 2.3.4): its stability after warm-up, 1 sigma per axis."""

    stability: ErrorAngle = 0.5 * ARCSEC


class GimbalSpec(StrictModel):
    """The star tracker's gimbal servo hardware (Sec. 3.3; Tables 3-8/3-9, Figure 3-12)."""

    inertia: servo.Inertia = parse_quantity("0.16 ft-lb-s^2", "inertia")  # Tables 3-8/3-9
    inner_inertia: servo.Inertia = parse_quantity("0.039 ft-lb-s^2", "inertia")  # Sec. 3.3.3
    outer_inertia: servo.Inertia = parse_quantity("0.098 ft-lb-s^2", "inertia")  # Sec. 3.3.3
    amplifier_gain: servo.Ranged("voltage_gain", 1e-6, 1e6, "V/V") = 4.0  # KA
    motor_constant: servo.Ranged("torque_per_voltage", 1e-6, 1e4, "ft-lb/V") = parse_quantity(
        "0.0312 ft-lb/V", "torque_per_voltage"
    )  # Km
    sensor_scale: servo.Ranged("voltage_per_angle", 1e-3, 1e9, "V/rad") = 1375.0  # Ks
    coulomb_friction: servo.Torque = parse_quantity("0.2 ft-lb", "torque")
    limit_cycle_rate: servo.Rate = math.radians(0.04)  # the rate the gimbal reverses at
    sensor_bandwidth: servo.Frequency = parse_quantity("25 Hz", "angular_frequency")
    housing_inertia: servo.Inertia = parse_quantity("0.065 ft-lb-s^2", "inertia")
    telescope_inertia: servo.Inertia = parse_quantity("0.1 ft-lb-s^2", "inertia")
    stiffness: Quantity("torque_per_angle", positive=True) = parse_quantity(
        "45000 ft-lb/rad", "torque_per_angle"
    )
    damping_ratio: Between(1e-5, 0.99, "damping ratio", "structural damping") = 0.003


def _dpa() -> flight_software.ProcessorSpec:
    return flight_software.ProcessorSpec(
        name="PADS DPA (Sec. 2.3.5, 5.0)", instruction_time="10 us", memory_words=8192
    )


class SystemSpec(StrictModel):
    """A ``pads-system/1`` file (``base:`` merged)."""

    schema_: str = Field(alias="schema")
    title: str = ""
    description: str = ""
    vehicle: simulation.VehicleSpec = simulation.VehicleSpec()
    gyro: SystemGyroSpec = SystemGyroSpec()
    tracker: SystemTrackerSpec = SystemTrackerSpec()
    sensor_electronics: SensorElectronicsSpec = SensorElectronicsSpec()
    reference_block: ReferenceBlockSpec = ReferenceBlockSpec()
    flight: simulation.FlightSpec = simulation.FlightSpec()
    processor: flight_software.ProcessorSpec = Field(default_factory=_dpa)
    gimbal: GimbalSpec = GimbalSpec()


class StudySystem(StrictModel):
    """A study's ``system:`` key, validated (its messages located under ``system``)."""

    system: SystemSpec
