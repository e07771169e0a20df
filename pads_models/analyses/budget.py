"""Error-budget rollup of Section 3.1 (Tables 3-1 to 3-4): system -> assembly -> source.

A budget is a tree of ``BudgetNode``; leaves carry a 1-sigma contribution (radians), either
given directly or computed by one of ``SOURCE_MODELS`` from hardware figures.  ``rollup``
combines children by RSS (the report's rule) or linear sum, compares each node with its
allocation and, optionally, with the value the report printed.  Angles are radians inside;
``unit_rad`` of a budget is only the unit its numbers are shown and compared in.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field, replace
from typing import Callable, Iterator, Mapping

from pads_models import cache as user_cache
from pads_models import sources
from pads_models.analyses import error_models
from pads_models.analyses.roundoff import GEO_RATE_RAD_PER_S
from pads_models.hardware import inductosyn, leaves, star_sensor
from pads_models.hardware.derivation import inputs_of, shown, shown_field, yaml_key
from pads_models.units import convert

REQUIRED = object()


# --------------------------------------------------------------------------- source models


@dataclass(frozen=True)
class Param:
    """One parameter of a source model: ``kind`` is a units kind (see ``units.UNITS``) or one
    of ``number``, ``count``, ``word_bits`` (8 to 64), ``cycles`` (0 or more), ``flag``,
    ``choice``, ``offset_terms``."""

    kind: str
    doc: str
    default: object = REQUIRED
    choices: tuple[str, ...] = ()
    positive: bool = False  # zero is refused too (the model divides by it)


@dataclass(frozen=True)
class SourceModel:
    """A parameterised budget leaf: ``evaluate(params)`` -> (sigma_rad, basis text).

    ``alternatives`` lists groups of parameters of which exactly one group must be given."""

    name: str
    doc: str
    params: dict[str, Param]
    evaluate: Callable[[dict], tuple[float, str]]
    alternatives: tuple[tuple[str, ...], ...] = ()


def _show(value_si: float, kind: str, unit: str) -> str:
    return f"{convert(value_si, kind, unit):.6g} {unit}"


def _rotation(p: dict) -> tuple[float, str]:
    if p.get("rotation") is not None:
        return p["rotation"], _show(p["rotation"], "angle", "deg")
    angle = error_models.swept_angle_rad(p["rate"], p["interval"])
    return angle, (
        f"{_show(p['rate'], 'rate', 'deg/s')} x {_show(p['interval'], 'time', 's')}"
        f" = {_show(angle, 'angle', 'deg')}"
    )


def _bias(p):
    sigma = error_models.bias_over_interval_rad(p["rate"], p["interval"], p["at"])
    return sigma, (
        f"{_show(p['rate'], 'rate', 'deg/hr')} x {_show(p['interval'], 'time', 's')}"
        f" ({p['at']} of interval)"
    )


def _random_walk(p):
    if p.get("arw") is not None:
        arw, given = p["arw"], _show(p["arw"], "arw", "deg/sqrt(hr)")
    else:
        arw = p["sigma_ref"] / math.sqrt(p["interval_ref"])
        given = (
            f"{_show(p['sigma_ref'], 'angle', 'arcsec')} in {_show(p['interval_ref'], 'time', 's')}"
        )
    sigma = error_models.random_walk_over_interval_rad(arw, p["interval"])
    return sigma, f"{given} x sqrt({_show(p['interval'], 'time', 's')})"


def _scale_factor(p):
    rotation, text = _rotation(p)
    return (
        error_models.scale_factor_error_rad(p["ratio"], rotation),
        f"{p['ratio'] * 1e6:.6g} ppm x ({text})",
    )


def _misalignment(p):
    rotation, text = _rotation(p)
    return (
        error_models.misalignment_error_rad(p["angle"], rotation),
        f"{_show(p['angle'], 'angle', 'arcsec')} (rad) x ({text})",
    )


def _quant_lsb(p):
    return (
        error_models.quantization_lsb_rad(p["lsb"]),
        f"1 LSB of {_show(p['lsb'], 'angle', 'arcsec')}",
    )


def _quant_uniform(p):
    return (
        error_models.quantization_uniform_rad(p["lsb"]),
        f"{_show(p['lsb'], 'angle', 'arcsec')} / sqrt(12)",
    )


def _nea(p):
    phot = star_sensor.Photometry(
        ifov_rad=p["ifov"],
        ref_magnitude=p["ref_magnitude"],
        ref_irradiance_W_per_m2=p["ref_irradiance"],
        aperture_m2=p["aperture"],
        responsivity_A_per_W=p["responsivity"],
        transmission=p["transmission"],
        sample_time_s=p["sample_time"],
        scan_frequency_hz=p["scan_frequency"],
        bandwidth_hz=p["bandwidth"],
        background_e_per_s=p["background_e_per_s"],
        excess_noise_factor=p["excess_noise_factor"],
    )
    chain = star_sensor.nea_chain(p["magnitude"], phot)
    return chain.nea_rad, (
        f"m={p['magnitude']:.3g}: I={chain.photocurrent_A:.3g} A, "
        f"N={chain.electrons_per_sample:.0f} e-/sample, "
        f"{_show(chain.scan_error_rad, 'angle', 'arcsec')}/scan, "
        f"n={chain.samples_per_measurement:g}"
    )


def _voltage_offsets(p):
    total_V = math.sqrt(sum((t["gain"] * t["offset"]) ** 2 for t in p["terms"]))
    return total_V / p["scale_factor"], (
        f"RSS(gain x offset) = {total_V * 1e3:.4g} mV / "
        f"{_show(p['scale_factor'], 'voltage_per_angle', 'mV/arcsec')}"
    )


def _phase_error(p):
    sigma = inductosyn.phase_error_rad(p["phase"], p["speed"], p["relative"])
    return sigma, (
        f"{_show(p['phase'], 'angle', 'deg')} el / {p['speed']}"
        + (" / 2 (relative)" if p["relative"] else "")
    )


def _gain_imbalance(p):
    return (
        inductosyn.gain_imbalance_peak_rad(p["ratio"], p["speed"]),
        f"peak of atan((1+{p['ratio']:.4g}) tan phi) - phi, / {p['speed']}",
    )


def _computation(p):
    from pads_models.analyses.commutation import Coning
    from pads_models.analyses.computation import computation_error
    from pads_models.analyses.roundoff import Motion
    from pads_models.flight.word import Arithmetic

    fixed = p["arithmetic"] == "fixed"  # the floats have their own words and rounding
    arithmetic = Arithmetic.of(
        p["arithmetic"],
        p["word_bits"] if fixed else None,
        p["rounding"] if fixed else "round",
        p["renormalize_every"],
    )
    coning = (
        Coning(p["coning_amplitude"], p["coning_frequency"]) if p["coning_amplitude"] > 0 else None
    )
    e = computation_error(
        arithmetic,
        p["level1_period"],
        p["interval"],
        p["duration"],
        Motion(p["orbit_rate"], p["limit_cycle_rate"], p["limit_cycle_amplitude"]),
        coning,
    )
    return e.sigma_rad, (
        f"{arithmetic.label}: round-off {_show(e.roundoff_rad, 'angle', 'arcsec')} (+) "
        f"commutation {_show(e.commutation_rad, 'angle', 'arcsec')} per "
        f"{_show(p['interval'], 'time', 's')} update, Level 1 every "
        f"{_show(p['level1_period'], 'time', 's')}"
    )


_INTERVAL = Param("time", "update interval over which the error grows")
_ROTATION = {
    "rotation": Param("angle", "angle turned over the interval", None),
    "rate": Param("rate", "limit-cycle (or body) rate; rotation = |rate| x interval", None),
    "interval": Param("time", "update interval", None),
}
_PHOT = star_sensor.Photometry()

SOURCE_MODELS: dict[str, SourceModel] = {
    m.name: m
    for m in [
        SourceModel(
            "bias_over_interval",
            "rate error integrated linearly over the interval "
            "(Table 3-4: 0.002 deg/hr x 5 min = 0.6 arcsec)",
            {
                "rate": Param("rate", "1-sigma rate error"),
                "interval": _INTERVAL,
                "at": Param(
                    "choice",
                    "end (report), rms or mean of the ramp",
                    "end",
                    tuple(error_models.AT_FACTORS),
                ),
            },
            _bias,
        ),
        SourceModel(
            "random_walk_over_interval",
            "angle random walk, N sqrt(T)",
            {
                "arw": Param("arw", "angle random walk coefficient", None),
                "sigma_ref": Param("angle", "1-sigma angle after interval_ref", None),
                "interval_ref": Param(
                    "time", "reference interval of sigma_ref", None, positive=True
                ),
                "interval": _INTERVAL,
            },
            _random_walk,
            alternatives=(("arw",), ("sigma_ref", "interval_ref")),
        ),
        SourceModel(
            "scale_factor",
            "scale-factor error x rotation (Table 3-4: 100 ppm x 1.5 deg)",
            {"ratio": Param("ratio", "1-sigma scale-factor error"), **_ROTATION},
            _scale_factor,
            alternatives=(("rotation",), ("rate", "interval")),
        ),
        SourceModel(
            "misalignment",
            "input-axis misalignment x cross-axis rotation (Table 3-4)",
            {"angle": Param("angle", "1-sigma misalignment"), **_ROTATION},
            _misalignment,
            alternatives=(("rotation",), ("rate", "interval")),
        ),
        SourceModel(
            "quantization_lsb",
            "one whole LSB (the report's gyro pulse weight)",
            {"lsb": Param("angle", "least significant bit")},
            _quant_lsb,
        ),
        SourceModel(
            "quantization_uniform",
            "uniform quantization, LSB / sqrt(12)",
            {"lsb": Param("angle", "least significant bit")},
            _quant_uniform,
        ),
        SourceModel(
            "nea_photon",
            "photon-noise NEA of Sec. 4.1.1 (1.24 arcsec at +3.5 Mv)",
            {
                "magnitude": Param("magnitude", "instrument magnitude of the star", 3.5),
                "ifov": Param("angle", "instantaneous field of view", _PHOT.ifov_rad),
                "ref_magnitude": Param("magnitude", "magnitude of ref_irradiance", 3.5),
                "ref_irradiance": Param(
                    "irradiance",
                    "S-20-weighted irradiance at ref_magnitude",
                    _PHOT.ref_irradiance_W_per_m2,
                ),
                "aperture": Param("area", "collecting aperture", _PHOT.aperture_m2, positive=True),
                "responsivity": Param(
                    "responsivity", "peak S-20 response", _PHOT.responsivity_A_per_W, positive=True
                ),
                "transmission": Param(
                    "ratio", "optics transmission", _PHOT.transmission, positive=True
                ),
                "sample_time": Param(
                    "time", "axis sample time", _PHOT.sample_time_s, positive=True
                ),
                "scan_frequency": Param(
                    "frequency", "scan (sweep) frequency", _PHOT.scan_frequency_hz, positive=True
                ),
                "bandwidth": Param(
                    "frequency", "tracking bandwidth B", _PHOT.bandwidth_hz, positive=True
                ),
                "background_e_per_s": Param("number", "background photoelectron rate", 0.0),
                "excess_noise_factor": Param("number", "multiplier variance factor", 1.0),
            },
            _nea,
        ),
        SourceModel(
            "voltage_offsets",
            "RSS of gain x voltage offset over the sensor scale factor "
            "(Sec. 4.1.1 null shift: 0.072 arcsec)",
            {
                "terms": Param("offset_terms", "list of {gain, offset}"),
                "scale_factor": Param(
                    "voltage_per_angle", "sensor output scale factor", positive=True
                ),
            },
            _voltage_offsets,
        ),
        SourceModel(
            "phase_error",
            "Inductosyn electrical phase error / speed (Sec. 4.2.1)",
            {
                "phase": Param("angle", "electrical phase error"),
                "speed": Param("count", "Inductosyn speed (poles pairs per turn)", 256),
                "relative": Param("flag", "error in the A-B relative phase", False),
            },
            _phase_error,
        ),
        SourceModel(
            "computation",
            "what the flight computer adds per update: round-off of the "
            "Level-1 algorithm in its arithmetic against float64 (Figure 5-4) (+) its "
            "commutation error against the true rotation (Figure 5-5); "
            "analyses.computation",
            {
                "interval": _INTERVAL,
                "arithmetic": Param(
                    "choice",
                    "fixed point (the DPA's), float32 or float64",
                    "fixed",
                    ("fixed", "float32", "float64"),
                ),
                "word_bits": Param(
                    "word_bits",
                    "fixed-point word length (the DPA's double precision on 16-bit words: 32)",
                    32,
                ),
                "rounding": Param(
                    "choice",
                    "fixed-point products rounded or truncated",
                    "round",
                    ("round", "truncate"),
                ),
                "renormalize_every": Param(
                    "cycles",
                    "Level-1 cycles between renormalisations of the Euler parameters (0: never)",
                    1,
                ),
                "level1_period": Param("time", "Level-1 period (Sec. 2.3.6)", 0.2, positive=True),
                "duration": Param(
                    "time", "run over which the per-update RMS is taken", 7200.0, positive=True
                ),
                "orbit_rate": Param(
                    "rate", "earth-pointing rate about pitch (GEO)", GEO_RATE_RAD_PER_S
                ),
                "limit_cycle_rate": Param(
                    "rate", "limit-cycle rate (Table 3-4 note 1)", math.radians(0.005)
                ),
                "limit_cycle_amplitude": Param("angle", "limit-cycle dead band", math.radians(0.1)),
                "coning_amplitude": Param("angle", "coning amplitude (0: none)", 0.0),
                "coning_frequency": Param("frequency", "coning frequency", 1.0, positive=True),
            },
            _computation,
        ),
        SourceModel(
            "gain_imbalance",
            "sine/cosine channel gain mismatch, peak error (Sec. 4.2.1)",
            {
                "ratio": Param("ratio", "relative gain mismatch"),
                "speed": Param("count", "Inductosyn speed", 256),
            },
            _gain_imbalance,
        ),
    ]
}


MAX_SIGMA_RAD = math.pi  # beyond it a small-angle error budget means nothing


def check_input(name: str, param: Param, value) -> None:
    """Raise ValueError unless ``value`` is what ``param`` takes (the study schema's rule)."""
    from pads_models.units import KIND_NAMES, UNITS

    if param.kind in UNITS or param.kind == "number":
        what = KIND_NAMES.get(param.kind, param.kind.replace("_", " "))
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or not math.isfinite(value)
        ):
            raise ValueError(f"{name}: expected a finite {what}, got {value!r}")
        if param.positive and not value > 0:
            raise ValueError(f"{name}: expected a positive {what}, got {value:g}")
        if param.kind != "magnitude" and value < 0:
            raise ValueError(f"{name}: expected a non-negative {what}, got {value:g}")
    elif param.kind == "word_bits" and (
        isinstance(value, bool) or not isinstance(value, int) or not 8 <= value <= 64
    ):
        raise ValueError(f"{name}: expected a word length in bits from 8 to 64, got {value!r}")
    elif param.kind == "cycles" and (
        isinstance(value, bool) or not isinstance(value, int) or value < 0
    ):
        raise ValueError(f"{name}: expected a whole number of cycles (0: never), got {value!r}")
    elif param.kind == "count" and (
        isinstance(value, bool) or not isinstance(value, int) or value < 1
    ):
        raise ValueError(f"{name}: expected a whole number of at least 1, got {value!r}")
    elif param.kind == "choice" and value not in param.choices:
        raise ValueError(f"{name}: expected one of {', '.join(param.choices)}, got {value!r}")


def evaluate_source(model: str, params: Mapping, divisor: float = 1.0) -> tuple[float, str]:
    """1-sigma contribution (rad) and its basis text for a parameterised leaf.  ``params``
    are SI values keyed as in ``SOURCE_MODELS[model].params`` (checked); missing ones take
    defaults.  ``divisor`` turns a peak or worst-case figure into 1 sigma (3, sqrt 3,
    sqrt 2, ...)."""
    spec = SOURCE_MODELS[model]
    full = {name: params.get(name, p.default) for name, p in spec.params.items()}
    missing = [name for name, value in full.items() if value is REQUIRED]
    if missing:
        raise ValueError(f"{model}: missing parameter(s) {', '.join(missing)}")
    for name, value in full.items():
        if value is not None:
            check_input(name, spec.params[name], value)
    if not (math.isfinite(divisor) and divisor > 0):
        raise ValueError(f"divisor: expected a positive number, got {divisor!r}")
    try:
        sigma, basis = spec.evaluate(full)
    except ArithmeticError as exc:
        raise ValueError(str(exc)) from None
    if divisor != 1.0:
        basis += f" / {divisor:.4g}"
    sigma /= divisor
    if not sigma <= MAX_SIGMA_RAD:
        raise ValueError(
            f"sigma {math.degrees(sigma):.3g} deg is beyond 180 deg, where a "
            "small-angle budget means nothing"
        )
    return sigma, basis


ERROR_SOURCE = "error_source"  # a leaf of a registry error source (pads_models.sources)


def budget_sources() -> tuple[str, ...]:
    """The registry's error sources that declare a budget formula (``ErrorSource.budget``)."""
    return tuple(s.name for s in sources.SOURCES if s.budget is not None)


def budget_source(name: str):
    """Registry source ``name`` (``pads_models.sources``) of a ``model: error_source`` leaf;
    ValueError for a source the registry does not have or one that declares no formula."""
    formulas = ", ".join(budget_sources())
    if name not in sources.BY_NAME:
        raise ValueError(
            f"unknown error source {name!r} (error sources with a budget formula: {formulas})"
        )
    source = sources.BY_NAME[name]
    if source.budget is None:
        raise ValueError(
            f"error source {name!r} declares no budget formula (error sources with one: "
            f"{formulas}); give the leaf a sigma or a model"
        )
    return source


def error_source_sigma(name: str, values: tuple) -> tuple[float, str]:
    """1-sigma per-axis contribution (rad) and basis text of a ``model: error_source`` leaf:
    the budget formula registry source ``name`` declares, of its parameters' ``values`` (in
    the order and units of ``ErrorSource.parameters``)."""
    sigma, basis = budget_source(name).budget(*values)
    return sigma, f"{ERROR_SOURCE} {name}: {basis}"


# --------------------------------------------------------------------------- the tree


@dataclass(frozen=True)
class Printed:
    """A value printed in the source document, with the tolerance its printed digits imply
    (half a unit in the last printed decimal), in the budget's display unit."""

    value: float
    tolerance: float

    def agrees(self, computed: float) -> bool:
        return abs(computed - self.value) <= self.tolerance * (1 + 1e-9)


def _check_angle(node_id: str, name: str, value: float | None) -> None:
    if value is not None and not (math.isfinite(value) and 0 <= value <= MAX_SIGMA_RAD):
        raise ValueError(
            f"node '{node_id}': {name}: expected an angle between 0 and 180 deg, got {value!r} rad"
        )


@dataclass(frozen=True)
class BudgetNode:
    """A group (``children``), a direct leaf (``sigma_rad``) or a model leaf (``model``, one
    of ``SOURCE_MODELS``, with its SI inputs ``params`` and ``divisor``: ``sigma_rad`` is
    computed from them).  ``reported_sigma`` and ``reported_var`` are the report's printed
    values in the budget's display unit, ``known_difference`` why the computed values are
    known to disagree with them; ``error_type`` (bias, random, periodic, drift) is
    inherited by the children.  ``references`` names the study parameter behind an input
    (a key of ``params``, or ``sigma`` / ``allocation``), for what-ifs.  ``from_cache`` is
    set when the model's value was read from the user's cache rather than computed."""

    id: str
    name: str
    sigma_rad: float | None = None
    children: tuple[BudgetNode, ...] = ()
    combine: str = "rss"
    allocation_rad: float | None = None
    reported_sigma: Printed | None = None
    reported_var: Printed | None = None
    known_difference: str | None = None
    basis: str = ""
    source: str = ""
    note: str = ""
    error_type: str | None = None
    model: str | None = None
    params: Mapping = field(default_factory=dict)
    divisor: float = 1.0
    references: Mapping = field(default_factory=dict)
    from_cache: bool = False
    leaf: str | None = None  # a hardware leaf (hardware.leaves.LEAVES) ...
    designs: Mapping = field(default_factory=dict)  # ... and its inputs, {system path: design}
    equation: str = ""  # a hardware leaf's, in symbols

    def __post_init__(self):
        if self.combine not in ("rss", "linear"):
            raise ValueError(
                f"node '{self.id}': combine: expected rss or linear, got {self.combine!r}"
            )
        if self.leaf is not None:
            if self.sigma_rad is None:
                spec = leaves.LEAVES[self.leaf]
                try:
                    derived = leaves.derive(spec, self.designs)
                except ValueError as exc:
                    raise ValueError(f"node '{self.id}' ({spec.model}): {exc}") from None
                object.__setattr__(self, "sigma_rad", derived.sigma_rad)
                object.__setattr__(self, "basis", f"{spec.model}: {derived.basis}")
                object.__setattr__(self, "equation", derived.equation)
        elif self.model is not None:
            if self.model not in SOURCE_MODELS:
                raise ValueError(
                    f"node '{self.id}': unknown model {self.model!r} (models: "
                    f"{', '.join(SOURCE_MODELS)})"
                )
            if self.sigma_rad is None:
                try:
                    with user_cache.reads() as read:
                        sigma, basis = evaluate_source(self.model, self.params, self.divisor)
                except ValueError as exc:
                    raise ValueError(f"node '{self.id}' ({self.model}): {exc}") from None
                object.__setattr__(self, "sigma_rad", sigma)
                object.__setattr__(self, "from_cache", bool(read))
                object.__setattr__(self, "basis", f"{self.model}: {basis}")
        elif not self.children and self.sigma_rad is None:
            raise ValueError(f"leaf '{self.id}' has no sigma")
        _check_angle(self.id, "sigma", self.sigma_rad)
        _check_angle(self.id, "allocation", self.allocation_rad)

    @property
    def is_leaf(self) -> bool:
        return not self.children

    @property
    def provenance(self) -> str:
        """Where its sigma comes from: derived (a hardware model of the system's physical
        inputs), model (a budget model of the study's inputs), given (a number the study
        writes), or group."""
        if self.children:
            return "group"
        if self.leaf is not None:
            return "derived"
        return "given" if self.model is None and self.basis == "given" else "model"

    def physical_input(self, key: str) -> tuple[str, dataclasses.Field] | None:
        """(design path, field) of a physical input ``system.PATH.KEY`` of a hardware leaf."""
        if self.leaf is None or not key.startswith("system."):
            return None
        path, _, name = key.removeprefix("system.").rpartition(".")
        if path in self.designs and path not in leaves.SCALARS:
            found = leaves.input_field(path, name)
            return None if found is None else (path, found)
        if key.removeprefix("system.") in self.designs:
            return key.removeprefix("system."), None
        return None

    def physical_kind(self, key: str) -> str | None:
        """The units kind of a physical input ``system.PATH.KEY`` (None: not one of its)."""
        found = self.physical_input(key)
        if found is None:
            return None
        path, f = found
        return leaves.SCALARS[path] if f is None else f.metadata["kind"]

    def input_values(self) -> dict[str, str]:
        """{``system.PATH.KEY``: value as a system file writes it} of a hardware leaf."""
        out = {}
        for key in self.physical_inputs():
            path, f = self.physical_input(key)
            if f is None:
                out[key] = shown(self.designs[path], leaves.SCALARS[path])
            else:
                out[key] = shown_field(self.designs[path], f)
        return out

    def physical_inputs(self) -> list[str]:
        """The ``system.PATH.KEY`` inputs of a hardware leaf."""
        out = []
        for path, design in self.designs.items():
            if path in leaves.SCALARS:
                out.append(f"system.{path}")
            else:
                out.extend(f"system.{path}.{yaml_key(f)}" for f in inputs_of(type(design)))
        return out

    def input_kind(self, key: str) -> str:
        """The unit kind of an input (``sigma`` and ``allocation`` are angles)."""
        if key in ("sigma", "allocation"):
            return "angle"
        kind = self.physical_kind(key)
        if kind is not None:
            return kind
        if self.leaf is not None:
            raise ValueError(
                f"node '{self.id}' has no input '{key}' (its physical inputs: "
                f"{', '.join(self.physical_inputs())}, and allocation)"
            )
        if self.model is None or key not in SOURCE_MODELS[self.model].params:
            known = (
                ["sigma", "allocation"]
                if self.model is None
                else list(SOURCE_MODELS[self.model].params) + ["allocation"]
            )
            raise ValueError(f"node '{self.id}' has no input '{key}' (inputs: {', '.join(known)})")
        return SOURCE_MODELS[self.model].params[key].kind

    def with_input(self, key: str, value: float) -> BudgetNode:
        """This node with one input set (SI), its sigma computed again."""
        self.input_kind(key)
        if key == "allocation":
            return replace(self, allocation_rad=value)
        if key == "sigma" and self.model is None and self.leaf is None:
            return replace(self, sigma_rad=value)
        found = self.physical_input(key)
        if found is not None:
            path, f = found
            if self.physical_kind(key) == "count":
                if value != round(value):
                    raise ValueError(f"{key}: expected a whole number, got {value:g}")
                value = int(round(value))
            design = value if f is None else replace(self.designs[path], **{f.name: value})
            return replace(self, designs={**self.designs, path: design}, sigma_rad=None)
        return replace(self, params={**self.params, key: value}, sigma_rad=None, basis="")


@dataclass(frozen=True)
class Budget:
    title: str
    elements: tuple[BudgetNode, ...]
    requirement_rad: float | None = None
    combine: str = "rss"
    unit: str = "arcsec"
    reported_total_sigma: Printed | None = None
    reported_total_allocation: Printed | None = None
    reported_total_known: str | None = None

    @property
    def unit_rad(self) -> float:
        return 1.0 / convert(1.0, "angle", self.unit)

    def root(self) -> BudgetNode:
        return BudgetNode(
            "total",
            "Total",
            children=self.elements,
            combine=self.combine,
            reported_sigma=self.reported_total_sigma,
            known_difference=self.reported_total_known,
        )

    def inputs(self, target: str) -> list[tuple[str, str]]:
        """The (node id, input) pairs a what-if target names: a study parameter (every input
        that references it) or ``node_id.input``."""
        found = [
            (n.id, key)
            for _, n in self.walk()
            for key, name in n.references.items()
            if name == target
        ] + [(n.id, target) for _, n in self.walk() if n.physical_input(target) is not None]
        if found:
            return found
        if target.startswith("system."):
            raise ValueError(
                f"'{target}' is not a physical input of the budget's hardware leaves"
                " (pads budget --format json lists each leaf's inputs)"
            )
        node_id, _, key = target.partition(".")
        node = next((n for _, n in self.walk() if n.id == node_id), None)
        if node is None or not key:
            raise ValueError(
                f"'{target}' is neither a parameter the budget uses nor "
                f"NODE_ID.INPUT of one of its nodes"
            )
        node.input_kind(key)
        return [(node_id, key)]

    def input_kind(self, target: str) -> str:
        """The unit kind of a what-if target (``time`` for ``update_interval``)."""
        kinds = {self.node(node_id).input_kind(key) for node_id, key in self.inputs(target)}
        if len(kinds) != 1:
            raise ValueError(f"'{target}' is used as {' and '.join(sorted(kinds))}")
        return kinds.pop()

    def node(self, node_id: str) -> BudgetNode:
        return next(n for _, n in self.walk() if n.id == node_id)

    def with_input(self, target: str, value: float) -> Budget:
        """The budget with a what-if applied: ``target`` (a parameter or ``node.input``) set
        to ``value`` (SI), every node that uses it computed again."""
        chosen: dict[str, list[str]] = {}
        for node_id, key in self.inputs(target):
            chosen.setdefault(node_id, []).append(key)

        def visit(node: BudgetNode) -> BudgetNode:
            if node.children:
                node = replace(node, children=tuple(visit(c) for c in node.children))
            for key in chosen.get(node.id, ()):
                node = node.with_input(key, value)
            return node

        return replace(self, elements=tuple(visit(e) for e in self.elements))

    def walk(self) -> Iterator[tuple[int, BudgetNode]]:
        """Depth-first (depth, node) over the elements, the root excluded."""

        def visit(node, depth):
            yield depth, node
            for child in node.children:
                yield from visit(child, depth + 1)

        for element in self.elements:
            yield from visit(element, 0)


def combine_sigmas(sigmas: list[float], rule: str) -> float:
    """RSS (independent, zero-mean errors: the report's rule) or linear (worst-case) sum."""
    if rule == "linear":
        return math.fsum(sigmas)
    return math.sqrt(math.fsum(s * s for s in sigmas))


# --------------------------------------------------------------------------- rollup


@dataclass(frozen=True)
class NodeResult:
    """One node of a rolled-up budget.  Angles in radians; ``var_share`` is this node's share
    of the total variance; ``report_diffs`` lists disagreements with the printed values,
    ``known_difference`` the study's reason when they are known."""

    id: str
    name: str
    depth: int
    parent: str | None
    is_leaf: bool
    sigma_rad: float  # what this node contributes to its parent
    computed_sigma_rad: float  # what the physics gives (equal unless as-reported)
    allocation_rad: float | None
    children_allocation_rad: float | None
    var_share: float
    over_allocation: bool
    suballocation_exceeded: bool
    report_diffs: tuple[str, ...]
    has_report: bool
    basis: str
    source: str
    note: str
    children: tuple[str, ...] = ()
    error_type: str | None = None
    known_difference: str | None = None
    from_cache: bool = False
    provenance: str = "group"  # BudgetNode.provenance

    @property
    def margin_rad(self) -> float | None:
        """Linear margin, allocation - sigma."""
        return None if self.allocation_rad is None else self.allocation_rad - self.sigma_rad

    @property
    def headroom_rad(self) -> float | None:
        """Quadrature (RSS) headroom sqrt(alloc^2 - sigma^2): the largest independent new error
        that still fits; negative when over allocation."""
        if self.allocation_rad is None:
            return None
        d = self.allocation_rad**2 - self.sigma_rad**2
        return math.copysign(math.sqrt(abs(d)), d)


@dataclass(frozen=True)
class Rollup:
    budget: Budget
    as_reported: bool
    total: NodeResult
    nodes: tuple[NodeResult, ...]  # depth-first, the total excluded

    def node(self, node_id: str) -> NodeResult:
        if node_id == "total":
            return self.total
        return next(n for n in self.nodes if n.id == node_id)

    @property
    def requirement_met(self) -> bool | None:
        req = self.budget.requirement_rad
        return None if req is None else self.total.sigma_rad <= req

    @property
    def unallocated_reserve_rad(self) -> float | None:
        """sqrt(requirement^2 - RSS of the element allocations^2) (0.45 arcsec for PADS)."""
        req, alloc = self.budget.requirement_rad, self.total.children_allocation_rad
        if req is None or alloc is None:
            return None
        d = req**2 - alloc**2
        return math.copysign(math.sqrt(abs(d)), d)

    def leaves(self) -> list[NodeResult]:
        return [n for n in self.nodes if n.is_leaf]

    @property
    def all_rss(self) -> bool:
        return (
            all(n.combine == "rss" for _, n in self.budget.walk() if not n.is_leaf)
            and self.budget.combine == "rss"
        )

    def by_error_type(self) -> dict[str, float]:
        """RSS of the leaves of each error type ("unclassified" without one), in radians;
        their squares add up to the total variance of an all-RSS budget."""
        groups: dict[str, list[float]] = {}
        for n in self.leaves():
            groups.setdefault(n.error_type or "unclassified", []).append(n.sigma_rad)
        return {t: combine_sigmas(s, "rss") for t, s in groups.items()}

    @property
    def bias_linear_total_rad(self) -> float | None:
        """The conservative mixed rule (report-reading.md Sec. 7.7; ECSS-E-ST-60-10C style): the
        RSS of the bias leaves added linearly to the RSS of the rest.  The report RSSes
        everything, treating biases as ensemble random variables.  None unless every group
        of the budget is RSS."""
        if not self.all_rss:
            return None
        parts = self.by_error_type()
        bias = parts.pop("bias", 0.0)
        return bias + combine_sigmas(list(parts.values()), "rss")

    def top_contributors(self, n: int) -> list[tuple[NodeResult, float]]:
        """The ``n`` leaves with the largest variance share, each with the total the budget
        would have without it (RSS budgets)."""
        total_var = self.total.sigma_rad**2
        ranked = sorted(self.leaves(), key=lambda r: r.var_share, reverse=True)[:n]
        return [(r, math.sqrt(max(total_var * (1 - r.var_share), 0.0))) for r in ranked]


def rollup(budget: Budget, as_reported: bool = False, check_report: bool = True) -> Rollup:
    """Roll the tree up.  With ``as_reported`` a node that carries a printed sigma contributes
    that value (reproducing the document exactly).  The report check compares the physics
    (computed) value with the printed one; turn it off when the inputs no longer are the
    report's (what-ifs)."""
    unit = budget.unit_rad
    results: dict[str, dict] = {}
    order: list[str] = []

    def visit(
        node: BudgetNode, depth: int, parent: str | None, inherited_type: str | None
    ) -> tuple[float, float]:
        if node.id != "total":
            order.append(node.id)
        error_type = node.error_type or inherited_type
        if node.is_leaf:
            computed = used = node.sigma_rad
        else:
            pairs = [visit(child, depth + 1, node.id, error_type) for child in node.children]
            used = combine_sigmas([p[0] for p in pairs], node.combine)
            computed = combine_sigmas([p[1] for p in pairs], node.combine)
        diffs = []
        value = computed / unit
        if check_report and node.reported_sigma and not node.reported_sigma.agrees(value):
            diffs.append(f"sigma {node.reported_sigma.value:g} vs computed {value:.4g}")
        if check_report and node.reported_var and not node.reported_var.agrees(value**2):
            diffs.append(f"var {node.reported_var.value:g} vs computed {value**2:.4g}")
        if as_reported and node.reported_sigma is not None and node.id != "total":
            used = node.reported_sigma.value * unit  # the total stays a rollup of its parts
        child_allocs = [c.allocation_rad for c in node.children]
        results[node.id] = dict(
            id=node.id,
            name=node.name,
            depth=depth,
            parent=parent,
            is_leaf=node.is_leaf,
            sigma_rad=used,
            computed_sigma_rad=computed,
            allocation_rad=node.allocation_rad,
            children_allocation_rad=(
                combine_sigmas(child_allocs, node.combine)
                if child_allocs and None not in child_allocs
                else None
            ),
            report_diffs=tuple(diffs),
            basis=node.basis,
            has_report=node.reported_sigma is not None or node.reported_var is not None,
            source=node.source,
            note=node.note,
            children=tuple(c.id for c in node.children),
            error_type=error_type,
            known_difference=node.known_difference,
            from_cache=node.from_cache,
            provenance=node.provenance if node.id != "total" else "group",
        )
        return used, computed

    total_sigma, _ = visit(budget.root(), -1, None, None)
    total_var = total_sigma**2

    def finish(r: dict) -> NodeResult:
        alloc, sub = r["allocation_rad"], r["children_allocation_rad"]
        if r["id"] == "total":
            alloc = budget.requirement_rad
        return NodeResult(
            **{**r, "allocation_rad": alloc},
            var_share=(r["sigma_rad"] ** 2 / total_var if total_var > 0 else 0.0),
            over_allocation=alloc is not None and r["sigma_rad"] > alloc * (1 + 1e-12),
            suballocation_exceeded=(
                alloc is not None and sub is not None and sub > alloc * (1 + 1e-12)
            ),
        )

    total = finish(results["total"])
    alloc_diff = budget.reported_total_allocation
    if (
        check_report
        and alloc_diff is not None
        and total.children_allocation_rad is not None
        and not alloc_diff.agrees(total.children_allocation_rad / unit)
    ):
        total = NodeResult(
            **{
                **total.__dict__,
                "report_diffs": total.report_diffs
                + (
                    f"allocation {alloc_diff.value:g} vs computed "
                    f"{total.children_allocation_rad / unit:.4g}",
                ),
            }
        )
    return Rollup(budget, as_reported, total, tuple(finish(results[i]) for i in order))


# --------------------------------------------------------------------------- what-ifs


@dataclass(frozen=True)
class Crossing:
    """Where a node's sigma crosses a limit along a swept parameter."""

    node_id: str
    limit: str  # "allocation" or "requirement"
    at: float  # parameter value (the sweep's own unit)
    direction: str  # "rises above" or "falls below"


@dataclass(frozen=True)
class Sweep:
    parameter: str
    unit: str
    values: tuple[float, ...]
    rollups: tuple[Rollup, ...]
    crossings: tuple[Crossing, ...] = field(default=())


def _excess_rad(r: Rollup, node_id: str) -> float | None:
    """sigma - limit of a node (the requirement for the total), None without a limit."""
    n = r.node(node_id)
    return None if n.allocation_rad is None else n.sigma_rad - n.allocation_rad


def sweep(
    make_budget: Callable[[float], Budget],
    parameter: str,
    unit: str,
    values: list[float],
    node_ids: list[str] | None = None,
    as_reported: bool = False,
    bisections: int = 50,
) -> Sweep:
    """Roll the budget up at each parameter value and locate, by bisection between grid
    points, where the total crosses the requirement and each node its allocation."""
    rollups = [rollup(make_budget(v), as_reported) for v in values]
    ids = node_ids or ["total"] + [e.id for e in rollups[0].budget.elements]
    crossings = []
    for node_id in ids:
        limit = "requirement" if node_id == "total" else "allocation"
        excess = [_excess_rad(r, node_id) for r in rollups]
        for i in range(len(values) - 1):
            e0, e1 = excess[i], excess[i + 1]
            if e0 is None or e1 is None or (e0 > 0) == (e1 > 0):
                continue
            lo, hi = values[i], values[i + 1]
            for _ in range(bisections):
                mid = 0.5 * (lo + hi)
                if (_excess_rad(rollup(make_budget(mid), as_reported), node_id) > 0) == (e0 > 0):
                    lo = mid
                else:
                    hi = mid
            crossings.append(
                Crossing(
                    node_id, limit, 0.5 * (lo + hi), "rises above" if e1 > 0 else "falls below"
                )
            )
    return Sweep(parameter, unit, tuple(values), tuple(rollups), tuple(crossings))


def elasticity(
    make_budget: Callable[[float], Budget],
    value: float,
    node_id: str = "total",
    rel_step: float = 1e-4,
) -> float:
    """d ln(sigma) / d ln(parameter) at ``value`` by central difference (0.284 for the PADS
    total against the update interval; report-reading.md Sec. 7.6)."""
    up = rollup(make_budget(value * (1 + rel_step))).node(node_id).sigma_rad
    down = rollup(make_budget(value * (1 - rel_step))).node(node_id).sigma_rad
    return _log_derivative(up, down, rel_step)


def _log_derivative(up: float, down: float, rel_step: float) -> float:
    """d ln(sigma) / d ln(p) from sigma at p (1 +- rel_step), a central difference."""
    return (math.log(up) - math.log(down)) / (math.log1p(rel_step) - math.log1p(-rel_step))


# a whole number has no derivative; a magnitude and a Celsius temperature have no ratio scale
NO_ELASTICITY = ("count", "magnitude", "temperature")


def physical_elasticities(budget: Budget, result: Rollup, rel_step: float = 1e-4) -> dict:
    """{``system.PATH.KEY``: d ln(total) / d ln(input)} of every non-zero numeric physical
    input of the hardware leaves, at its value: each leaf's own elasticity by central
    difference of its model, weighted by the leaf's d ln(total) / d ln(leaf) (its variance
    share through RSS groups; sigma_leaf / sigma_total through linear ones)."""
    nodes = {n.id: n for n in (*result.nodes, result.total)}
    rules = {n.id: n.combine for _, n in budget.walk()} | {"total": budget.combine}
    weight = {}
    for leaf in result.leaves():
        w, node = 1.0, leaf
        while node.id != "total":  # d ln(parent) / d ln(node), up to the total
            parent = nodes[node.parent]
            ratio = node.sigma_rad / parent.sigma_rad if parent.sigma_rad > 0 else 0.0
            w *= ratio if rules[parent.id] == "linear" else ratio**2
            node = parent
        weight[leaf.id] = w
    out: dict[str, float] = {}
    for _, node in budget.walk():
        if node.leaf is None or not node.sigma_rad > 0 or weight.get(node.id, 0) == 0:
            continue
        for key in node.physical_inputs():
            path, f = node.physical_input(key)
            value = node.designs[path] if f is None else getattr(node.designs[path], f.name)
            if node.physical_kind(key) in NO_ELASTICITY or isinstance(value, bool) or not value:
                continue
            try:
                up = node.with_input(key, value * (1 + rel_step)).sigma_rad
                down = node.with_input(key, value * (1 - rel_step)).sigma_rad
            except ValueError:
                continue
            if up > 0 and down > 0:
                e = _log_derivative(up, down, rel_step)
                out[key] = out.get(key, 0.0) + weight[node.id] * e
    return out


__all__ = [
    "Budget",
    "BudgetNode",
    "Crossing",
    "NodeResult",
    "Param",
    "Printed",
    "Rollup",
    "SOURCE_MODELS",
    "SourceModel",
    "Sweep",
    "combine_sigmas",
    "elasticity",
    "error_source_sigma",
    "physical_elasticities",
    "evaluate_source",
    "rollup",
    "sweep",
]
