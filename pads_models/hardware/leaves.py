"""The leaves of the error budget as the hardware models derive them (Table 3-1 to 3-3):
each ``Leaf`` names the model (a function of ``pads_models.hardware``) that derives the
budget element, the system paths of its inputs (a design of ``DESIGNS``, or a value the
simulation shares, ``SCALARS``) and the report section of its physics.  ``SIMULATION``
lists the simulation's parameters a system may write as ``derived``: each is the RSS of the
leaves of one error source, so the simulation, the covariance analysis and the budget read
one hardware description (docs/budget.md)."""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import reduce

from pads_models.hardware import gimbal_unit, inductosyn, reference_block, ssu_thermal, star_sensor
from pads_models.hardware import inductosyn_electronics as electronics
from pads_models.hardware.derivation import Derivation, Thermal, inputs_of, yaml_key
from pads_models.units import ARCSEC_PER_RAD


@dataclass(frozen=True)
class Leaf:
    """One budget leaf: ``derive(*inputs)`` of the ``inputs`` (system paths, in argument
    order); ``section`` its report section; ``tracker_type`` the star tracker it belongs to
    (a strapdown tracker has no SSU, SGU or Inductosyn)."""

    name: str
    derive: Callable[..., Derivation]
    inputs: tuple[str, ...]
    section: str
    tracker_type: str | None = "gimballed"  # the tracker it is of (None: any)

    @property
    def model(self) -> str:
        """The model's name: ``star_sensor.electronic_bias``."""
        module = self.derive.__module__.rsplit(".", 1)[-1]
        return f"{module}.{self.derive.__name__}"


# system path -> the design dataclass its section holds
DESIGNS: dict[str, type] = {
    "thermal": Thermal,
    "star_sensor.photometry": star_sensor.Photometry,
    "star_sensor.sensitivity": star_sensor.Sensitivity,
    "star_sensor.null_shift": star_sensor.NullShift,
    "star_sensor.structure": ssu_thermal.SsuStructure,
    "gimbal_unit.bearing": gimbal_unit.GimbalBearing,
    "gimbal_unit.structure": gimbal_unit.GimbalStructure,
    "gimbal_unit.inductosyn": inductosyn.InductosynDisc,
    "sensor_electronics.encoder": inductosyn.Encoder,
    "sensor_electronics.preamp": inductosyn.Preamp,
    "sensor_electronics.converter": inductosyn.PhaseConverter,
    "sensor_electronics.zero_crossing": electronics.ZeroCrossingDetectors,
    "sensor_electronics.logic": electronics.LogicPaths,
    "sensor_electronics.excitation": electronics.Excitation,
    "sensor_electronics.cross_coupling": electronics.CrossCoupling,
    "reference_block": reference_block.ReferenceBlock,
}
# system path -> the units kind of a single value a leaf reads (the simulation's too)
SCALARS: dict[str, str] = {"tracker.inductosyn.encoder_bits": "count"}

_DISC, _ENCODER = "gimbal_unit.inductosyn", "sensor_electronics.encoder"
_SEA = "sensor_electronics"


def _timed(model: Callable) -> Callable:
    """An encoder row's model of (design, encoder, disc, ...): its timing (``EncoderTiming``)
    is the system's encoder and Inductosyn speed, declared once."""

    @functools.wraps(model)
    def derive(design, encoder, disc, *rest):
        return model(design, electronics.EncoderTiming.of(encoder, disc), *rest)

    return derive


_BEARING, _SGU = "gimbal_unit.bearing", "gimbal_unit.structure"
LEAVES: dict[str, Leaf] = {
    leaf.name: leaf
    for leaf in (
        Leaf(
            "ssu_electronic_bias",
            star_sensor.electronic_bias,
            ("star_sensor.null_shift", "thermal"),
            "Sec. 4.1.1",
        ),
        Leaf(
            "ssu_thermomech",
            ssu_thermal.thermo_mechanical,
            ("star_sensor.structure", "thermal"),
            "Sec. 2.3.1.2, 2.4",
        ),
        Leaf(
            "ssu_nea",
            star_sensor.limiting_nea,
            ("star_sensor.photometry", "star_sensor.sensitivity"),
            "Sec. 4.1.1",
        ),
        Leaf("sgu_runout", gimbal_unit.runout, (_BEARING, _SGU), "Sec. 4.1.2"),
        Leaf("sgu_perpendicularity", gimbal_unit.perpendicularity, (_BEARING,), "Sec. 4.1.2"),
        Leaf("sgu_stress_relaxation", gimbal_unit.stress_relaxation, (_SGU,), "Sec. 2.3.1, 4.1.2"),
        Leaf(
            "sgu_thermal_shifts",
            gimbal_unit.thermal_shifts,
            (_SGU, "thermal"),
            "Sec. 4.1.2, 2.4",
        ),
        Leaf("inductosyn_1x", inductosyn.theta_mechanical, (_DISC,), "Sec. 4.1.2"),
        Leaf("inductosyn_256x", inductosyn.multispeed_mechanical, (_DISC,), "Sec. 4.1.2"),
        Leaf(
            "sea_gain_unbalance",
            inductosyn.gain_unbalance,
            ("sensor_electronics.preamp", _DISC),
            "Sec. 4.2.1.2",
        ),
        Leaf(
            "sea_a_phi",
            inductosyn.a_phi_converter,
            ("sensor_electronics.converter", _DISC),
            "Sec. 4.2.1.3",
        ),
        Leaf(
            "sea_resolution",
            inductosyn.resolution,
            (_ENCODER, _DISC, "tracker.inductosyn.encoder_bits"),
            "Sec. 4.2.1",
        ),
        Leaf(
            "sea_zero_crossing",
            _timed(electronics.zero_crossing_offset),
            (f"{_SEA}.zero_crossing", _ENCODER, _DISC, "thermal"),
            "Sec. 4.2.1, 2.4",
        ),
        Leaf(
            "sea_logic_phase",
            _timed(electronics.logic_phase_stability),
            (f"{_SEA}.logic", _ENCODER, _DISC, "thermal"),
            "Sec. 4.2.1.4, 2.4",
        ),
        Leaf(
            "sea_excitation_harmonics",
            _timed(electronics.excitation_harmonics),
            (f"{_SEA}.excitation", _ENCODER, _DISC),
            "Sec. 4.2.1.1",
        ),
        Leaf(
            "sea_cross_coupling",
            _timed(electronics.cross_coupling),
            (f"{_SEA}.cross_coupling", _ENCODER, _DISC),
            "Sec. 4.2.1.2",
        ),
        Leaf(
            "rba",
            reference_block.stability,
            ("reference_block", "thermal"),
            "Sec. 2.3.4, 2.4",
            tracker_type=None,
        ),
    )
}


def _sqrt2(system) -> float:
    return math.sqrt(2.0)


def _harmonic(system) -> float:
    """An Inductosyn harmonic as the system gives it: an amplitude (sqrt 2 sigma) or a sigma."""
    return math.sqrt(2.0) if system.tracker.inductosyn.harmonics_are == "amplitude" else 1.0


def _one(system) -> float:
    return 1.0


# a simulation parameter a system may write as ``derived``: the leaves whose RSS it is, and
# the factor from that 1 sigma to what the parameter is (a periodic error's amplitude)
SIMULATION: dict[str, tuple[tuple[str, ...], Callable]] = {
    "tracker.sensor_bias": (("ssu_electronic_bias", "ssu_thermomech"), _one),
    "tracker.sensor_noise": (("ssu_nea",), _one),
    "tracker.runout": (("sgu_runout",), _sqrt2),  # each gimbal's once-per-turn amplitude
    "tracker.perpendicularity": (("sgu_perpendicularity",), _one),
    "tracker.inductosyn.one_speed": (("inductosyn_1x",), _harmonic),
    "tracker.inductosyn.speed_256": (("inductosyn_256x", "sea_excitation_harmonics"), _harmonic),
    "tracker.inductosyn.speed_512": (
        ("sea_cross_coupling", "sea_gain_unbalance", "sea_a_phi"),
        _harmonic,
    ),
}


def _get(system, path: str):
    return reduce(getattr, path.split("."), system)


def design_of(system, path: str):
    """The design dataclass (or the scalar) at ``path`` of a validated system (SI values)."""
    value = _get(system, path)
    if path in SCALARS:
        return value
    cls = DESIGNS[path]
    return cls(**{f.name: getattr(value, yaml_key(f)) for f in inputs_of(cls)})


def designs_of(system, leaf: Leaf) -> dict[str, object]:
    """{path: design} of one leaf's inputs."""
    return {path: design_of(system, path) for path in leaf.inputs}


def derive(leaf: Leaf, designs: Mapping[str, object]) -> Derivation:
    """The leaf from its inputs ({path: design}); ValueError where the inputs take its
    arithmetic out of range."""
    try:
        return leaf.derive(*(designs[p] for p in leaf.inputs))
    except ArithmeticError as exc:
        raise ValueError(f"its inputs take the model out of range ({exc})") from None


def simulation_value(path: str, system) -> tuple[float, str]:
    """A ``derived`` simulation parameter: the RSS of its leaves times its factor (rad), and
    its basis text; ValueError naming the parameter where a leaf cannot be derived."""
    names, factor = SIMULATION[path]
    try:
        parts = [(n, derive(LEAVES[n], designs_of(system, LEAVES[n]))) for n in names]
    except ValueError as exc:
        raise ValueError(f"{path}: derived: {exc}") from None
    k = factor(system)
    total = k * math.sqrt(math.fsum(d.sigma_rad**2 for _, d in parts))
    shown = ", ".join(f"{name} {d.sigma_rad * ARCSEC_PER_RAD:.4g}" for name, d in parts)
    basis = f"RSS({shown})" if len(parts) > 1 else shown
    return total, (f"{basis} arcsec" if k == 1 else f"{k:.4g} x {basis} arcsec (amplitude)")


def input_field(path: str, key: str) -> dataclasses.Field | None:
    """The field of design ``path`` a system key names (None: not one of its inputs)."""
    return next((f for f in inputs_of(DESIGNS[path]) if yaml_key(f) == key), None)
