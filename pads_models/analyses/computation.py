"""The Computation row of Table 3-1 from the flight computer's own errors (report Sec. 3.1:
"the computational error in PADS is consistent with 32-bit computer accuracy"; Sec. 5.1,
Figures 5-4 and 5-5).

Between two star updates the attitude is the Level-1 algorithm's alone; what the computer
adds to it over one update interval is

* round-off: the gyro reference algorithm in the chosen arithmetic against the same
  algorithm in float64 on the same gyro pulses (``roundoff``), and
* commutation: the float64 algorithm, rate held constant over each Level-1 interval, against
  the true rotation (``commutation``) under the vehicle's limit cycle and, if given, coning,

each taken as the RMS over ``duration`` of the rotation added within one update interval
(``roundoff.per_update_arcsec``: the filter resets the attitude at each update, so an error
that grows within an interval and is then corrected is what the row is about).  The row is
their RSS (independent sources: one is the arithmetic, the other the algorithm).

The propagations do not depend on the update interval: they are memoised per process on
everything else, so a sweep of the interval (or an elasticity, or a crossing's bisection)
runs them once.  An interval that is not a whole number of Level-1 cycles is interpolated
linearly between the two whole numbers around it.

A row, once computed, is kept in the user's cache folder (``pads_models.cache``,
``computation/<key>.json``) so that ``pads budget`` does not pay numba's start-up and the two
2-hour runs each time (about 1.5 s against 0.5 s).  The key is the sha256 of every input, the
source of every module the row depends on and the numba and numpy versions: a change of any
of them is a different entry.  An entry is read only from a trusted folder
(``pads_models.cache``: the trust is there), from a regular file of at most 4 KiB, if it is
exactly the expected JSON object, echoes its key, carries the sha256 of its content and key
(which catches damage, not an attacker, who can compute it too) and holds finite angles from
0 to pi; anything else is recomputed and rewritten (atomically: written beside, then
renamed).  A row read from the cache is recorded (``cache.used``), so that the budget can say
so.  ``cache=False`` (or the cache turned off: ``PADS_NO_CACHE=1``, ``--no-cache``) skips it.

Before the user's cache, the row of the built-in arithmetics at the baseline's inputs is read
from ``computation_table`` (shipped with the package, keyed by every input, recomputed with
the kernels by the tests), so that the first ``pads budget`` after install compiles nothing;
``cache=False`` and the cache turned off compute it too.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import astuple, dataclass, fields
from functools import lru_cache
from pathlib import Path

from pads_models import cache as user_cache
from pads_models.analyses import computation_table
from pads_models.analyses.commutation import CommutationConfig, Coning
from pads_models.analyses.roundoff import Motion, RoundoffConfig
from pads_models.flight.word import Arithmetic
from pads_models.units import RAD_PER_ARCSEC

CACHE_FORMAT = "pads-computation-row/2"
CACHE_MAX_BYTES = 4096
DEPENDS_ON = (
    "analyses/computation.py",
    "analyses/roundoff.py",
    "analyses/commutation.py",
    "flight/word.py",
    "flight/arithmetic.py",
    "flight/gyro_reference.py",
    "hardware/vehicle.py",
    "hardware/gyro.py",
    "ground/rotations.py",
    "units.py",
)

COMMUTATION_SUBSTEPS = 16
"""Sub-intervals of the true attitude per Level-1 interval: its own commutation error is
1/256 of the algorithm's, so the row is within 0.4 % (the Figure 5-5 analysis uses 64)."""


@dataclass(frozen=True)
class ComputationError:
    """The Computation row's parts (rad, RMS over the run of the error added per update)."""

    roundoff_rad: float
    commutation_limit_cycle_rad: float
    commutation_coning_rad: float

    @property
    def commutation_rad(self) -> float:
        return math.hypot(self.commutation_limit_cycle_rad, self.commutation_coning_rad)

    @property
    def sigma_rad(self) -> float:
        return math.hypot(self.roundoff_rad, self.commutation_rad)


@lru_cache(maxsize=32)
def _roundoff_history(arithmetic: Arithmetic, level1_s: float, duration_s: float, motion: Motion):
    """(case, float64) attitude histories on the same pulses."""
    from pads_models import jit
    from pads_models.analyses import roundoff
    from pads_models.flight.arithmetic import kernels, propagate

    used = {
        "fixed": ("_fixed_kernel", "fixed_multiply"),
        "float32": ("_float32_kernel",),
        "float64": (),
    }[arithmetic.kind] + ("_float64_kernel",)
    jit.announce(
        "the fixed-point Level-1 kernels", [k for k in kernels() if k.__name__ in used]
    )  # those this case runs
    shared = roundoff.inputs(
        RoundoffConfig(cases=(arithmetic,), duration_s=duration_s, level1_s=level1_s, motion=motion)
    )
    p0, omega = shared.p_true[0], shared.omega_rad_per_s
    reference = Arithmetic("float64", 64, "round", arithmetic.renormalize_every)
    return (
        propagate(p0, omega, level1_s, arithmetic).p,
        propagate(p0, omega, level1_s, reference).p,
    )


@lru_cache(maxsize=32)
def _commutation_history(
    motion: str, level1_s: float, duration_s: float, limit_cycle: Motion, coning: Coning
):
    from pads_models.analyses import commutation

    config = CommutationConfig(
        motions=(motion,),
        level1_periods_s=(level1_s,),
        duration_s=duration_s,
        substeps=COMMUTATION_SUBSTEPS,
        limit_cycle=limit_cycle,
        coning=coning,
    )
    return commutation.histories(motion, level1_s, config)


def computation_error(
    arithmetic: Arithmetic,
    level1_s: float,
    update_interval_s: float,
    duration_s: float,
    motion: Motion | None = None,
    coning: Coning | None = None,
    cache: bool = True,
) -> ComputationError:
    """The Computation row's parts for an update interval (``motion`` None: the default
    GEO limit cycle; ``coning`` None: no coning)."""
    motion = Motion() if motion is None else motion
    inputs = _inputs(arithmetic, level1_s, update_interval_s, duration_s, motion, coning)
    on = cache and user_cache.enabled()
    shipped = computation_table.ROWS.get(json.dumps(inputs)) if on else None
    if shipped is not None:
        return ComputationError(*shipped)
    key = _key(inputs)
    found = _read(key) if cache else None
    if found is not None:
        return found
    out = _compute(arithmetic, level1_s, update_interval_s, duration_s, motion, coning)
    if cache:
        _write(key, out)
    return out


def _compute(arithmetic, level1_s, update_interval_s, duration_s, motion, coning):
    from pads_models.analyses.roundoff import per_update_arcsec

    steps = update_interval_s / level1_s
    if steps < 1:
        raise ValueError(
            f"interval: {update_interval_s:g} s is shorter than the Level-1 period ({level1_s:g} s)"
        )
    if duration_s < 2 * update_interval_s:
        raise ValueError(
            f"duration: {duration_s:g} s holds fewer than two update intervals "
            f"({update_interval_s:g} s)"
        )

    def per_update(p, reference):
        """Linear in the Level-1 cycles between the whole numbers around ``steps`` (an
        interval between them, as a sweep's bisection asks for, is continuous)."""
        lo = math.floor(steps + 1e-9)
        at_lo = per_update_arcsec(p, reference, lo)
        frac = steps - lo
        return (
            at_lo
            if frac < 1e-9
            else at_lo + frac * (per_update_arcsec(p, reference, lo + 1) - at_lo)
        )

    parts = [per_update(*_roundoff_history(arithmetic, level1_s, duration_s, motion))]
    for name, cone in (("limit_cycle", Coning()), ("coning", coning)):
        parts.append(
            0.0
            if cone is None
            else per_update(*_commutation_history(name, level1_s, duration_s, motion, cone))
        )
    return ComputationError(*(x * RAD_PER_ARCSEC for x in parts))


@lru_cache(maxsize=1)
def _code_digest() -> str:
    from importlib.metadata import version

    h = hashlib.sha256()
    root = Path(__file__).resolve().parents[1]
    for name in DEPENDS_ON:
        h.update(name.encode() + b"\0" + (root / name).read_bytes() + b"\0")
    for package in ("numba", "numpy"):
        h.update(f"{package}={version(package)}\0".encode())
    return h.hexdigest()


def _inputs(arithmetic, level1_s, update_interval_s, duration_s, motion, coning) -> list:
    """Every input of the row, as JSON values (the shipped table's key)."""
    return [
        list(astuple(arithmetic)),
        level1_s,
        update_interval_s,
        duration_s,
        list(astuple(motion)),
        None if coning is None else list(astuple(coning)),
    ]


def _key(inputs: list) -> str:
    text = json.dumps([CACHE_FORMAT, *inputs], allow_nan=False) + _code_digest()
    return hashlib.sha256(text.encode()).hexdigest()


def _path(key: str) -> Path | None:
    folder = user_cache.folder("computation")
    return None if folder is None else folder / f"{key}.json"


def _checksum(doc: dict) -> str:
    """sha256 of an entry's content and key (everything but the checksum itself)."""
    text = json.dumps({k: v for k, v in doc.items() if k != "sha256"}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def _read(key: str) -> ComputationError | None:
    """The cached row of ``key``, or None when absent, refused or not exactly what was
    written."""
    names = [f.name for f in fields(ComputationError)]
    path = _path(key)
    data = None if path is None else user_cache.read_entry(path, CACHE_MAX_BYTES)
    try:
        doc = json.loads(data) if data is not None else None
    except (ValueError, RecursionError):
        return None
    if (
        not isinstance(doc, dict)
        or set(doc) != {"format", "key", "sha256", *names}
        or doc["format"] != CACHE_FORMAT
        or doc["key"] != key
        or doc["sha256"] != _checksum(doc)
    ):
        return None
    values = [doc[n] for n in names]
    if not all(type(v) is float and math.isfinite(v) and 0.0 <= v <= math.pi for v in values):
        return None
    user_cache.used(f"computation/{path.name}")
    return ComputationError(*values)


def _write(key: str, row: ComputationError) -> None:
    """Store the row with its checksum (nothing when the cache is off or refused)."""
    path = _path(key)
    if path is None:
        return
    doc = {
        "format": CACHE_FORMAT,
        "key": key,
        **{f.name: float(getattr(row, f.name)) for f in fields(ComputationError)},
    }
    user_cache.write_entry(path, json.dumps({**doc, "sha256": _checksum(doc)}).encode())
