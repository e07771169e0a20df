"""The ``pads-system/1`` schema: the hardware and vehicle of one design, declared once.

A system's sections are the simulation study's hardware sections (``vehicle``, ``gyro``,
``tracker``, ``flight``), validated by the same specs (``schemas.hardware``), with the few
values only the error budget reads (Tables 3-2 to 3-4) added to them, and the sections the
other analyses read: ``sensor_electronics`` and ``reference_block`` (Table 3-3, Sec. 2.3.4),
``processor`` (the flight computer of Sec. 2.3.5, as ``pads-flight-software/1`` describes it)
and ``gimbal`` (the star tracker's gimbal servo hardware of Sec. 3.3).  Every value has the
report's value as default (docs/systems.md lists each with its reference).
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import AfterValidator, Field, create_model, model_validator

from pads_models.hardware import leaves
from pads_models.hardware.derivation import inputs_of, yaml_key
from pads_models.units import ARCSEC_PER_RAD, parse_quantity

from . import hardware
from .common import Between, Quantity, StrictModel

ARCSEC = 1.0 / ARCSEC_PER_RAD


class SystemGyroSpec(hardware.GyroSpec):
    """The Gyro Reference Assembly (Sec. 2.3.3; Table 3-6 truth), with Table 3-4's random
    drift, which only the budget reads."""

    random_drift: hardware.ErrorRate = math.radians(0.003) / 3600.0  # Table 3-4


class SystemTrackerSpec(hardware.TrackerSpec):
    """The Star Tracker Assembly (Sec. 2.3.1; Table 3-6 truth)."""


def _finite_number(value: float) -> float:
    if not math.isfinite(value):
        raise ValueError(f"expected a finite number, got {value!r}")
    return value


def _input_type(kind: str):
    """The schema type of a physical input of ``kind`` (hardware.derivation.SUFFIX)."""
    if kind == "count":
        return Annotated[int, Field(ge=1)]
    if kind == "number":
        return Annotated[float, AfterValidator(_finite_number)]
    return Quantity(kind)


def _class_name(path: str) -> str:
    """``star_sensor.null_shift`` -> ``StarSensorNullShiftSpec``."""
    return "".join(part.title() for part in path.replace(".", "_").split("_")) + "Spec"


def _design_section(path: str, cls: type) -> type[StrictModel]:
    """The schema of a design's section: one key per physical input (its name without the
    unit suffix), the design's own checks run on the validated values."""
    fields = {yaml_key(f): (_input_type(f.metadata["kind"]), f.default) for f in inputs_of(cls)}

    def check(self):
        try:
            leaves.DESIGNS[path](**{f.name: getattr(self, yaml_key(f)) for f in inputs_of(cls)})
        except ValueError as exc:
            for f in inputs_of(cls):  # the message names the key, not the SI field
                exc = ValueError(str(exc).replace(f.name, yaml_key(f)))
            raise exc from None
        return self

    return create_model(
        _class_name(path),
        __base__=StrictModel,
        __doc__=(cls.__doc__ or "").strip().splitlines()[0],
        __validators__={"_design": model_validator(mode="after")(check)},
        **fields,
    )


def _sections() -> dict[str, tuple[type, object]]:
    """The system's physical-input sections, nested by path (``star_sensor.null_shift``)."""
    tree: dict = {}
    for path, cls in leaves.DESIGNS.items():
        *parents, last = path.split(".")
        node = tree
        for part in parents:
            node = node.setdefault(part, {})
        node[last] = _design_section(path, cls)

    def build(name: str, node) -> type:
        if not isinstance(node, dict):
            return node
        children = {k: build(f"{name}.{k}", v) for k, v in node.items()}
        return create_model(
            _class_name(name),
            __base__=StrictModel,
            **{k: (v, v()) for k, v in children.items()},
        )

    return {k: (model := build(k, v), model()) for k, v in tree.items()}


class GimbalSpec(StrictModel):
    """The star tracker's gimbal servo hardware (Sec. 3.3; Tables 3-8/3-9, Figure 3-12)."""

    inertia: hardware.Inertia = parse_quantity("0.16 ft-lb-s^2", "inertia")  # Tables 3-8/3-9
    inner_inertia: hardware.Inertia = parse_quantity("0.039 ft-lb-s^2", "inertia")  # Sec. 3.3.3
    outer_inertia: hardware.Inertia = parse_quantity("0.098 ft-lb-s^2", "inertia")  # Sec. 3.3.3
    amplifier_gain: hardware.Ranged("voltage_gain", 1e-6, 1e6, "V/V") = 4.0  # KA
    motor_constant: hardware.Ranged("torque_per_voltage", 1e-6, 1e4, "ft-lb/V") = parse_quantity(
        "0.0312 ft-lb/V", "torque_per_voltage"
    )  # Km
    sensor_scale: hardware.Ranged("voltage_per_angle", 1e-3, 1e9, "V/rad") = 1375.0  # Ks
    coulomb_friction: hardware.Torque = parse_quantity("0.2 ft-lb", "torque")
    limit_cycle_rate: hardware.Rate = math.radians(0.04)  # the rate the gimbal reverses at
    sensor_bandwidth: hardware.Frequency = parse_quantity("25 Hz", "angular_frequency")
    housing_inertia: hardware.Inertia = parse_quantity("0.065 ft-lb-s^2", "inertia")
    telescope_inertia: hardware.Inertia = parse_quantity("0.1 ft-lb-s^2", "inertia")
    stiffness: Quantity("torque_per_angle", positive=True) = parse_quantity(
        "45000 ft-lb/rad", "torque_per_angle"
    )
    damping_ratio: Between(1e-5, 0.99, "damping ratio", "structural damping") = 0.003


def _dpa() -> hardware.ProcessorSpec:
    return hardware.ProcessorSpec(
        name="PADS DPA (Sec. 2.3.5, 5.0)", instruction_time="10 us", memory_words=8192
    )


class DerivedValue(StrictModel):
    """A value a resolved system derived (``study.system.derive_simulation``)."""

    value: str
    basis: str


class _Sections(StrictModel):
    """A ``pads-system/1`` file (``base:`` merged)."""

    schema_: str = Field(alias="schema")
    title: str = ""
    description: str = ""
    # written by pads in a resolved system: the values it derived, each with its basis
    derived: dict[Literal[tuple(leaves.SIMULATION)], DerivedValue] = {}
    vehicle: hardware.VehicleSpec = hardware.VehicleSpec()
    gyro: SystemGyroSpec = SystemGyroSpec()
    tracker: SystemTrackerSpec = SystemTrackerSpec()
    flight: hardware.FlightSpec = hardware.FlightSpec()
    processor: hardware.ProcessorSpec = Field(default_factory=_dpa)
    gimbal: GimbalSpec = GimbalSpec()


# the sections above and the physical inputs of the hardware models (hardware.leaves.DESIGNS)
SystemSpec = create_model("SystemSpec", __base__=_Sections, **_sections())
SystemSpec.__doc__ = _Sections.__doc__


class StudySystem(StrictModel):
    """A study's ``system:`` key, validated (its messages located under ``system``)."""

    system: SystemSpec
