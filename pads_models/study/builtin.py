"""The studies shipped with pads, reachable by name from any folder:
``builtin:budget/pads_baseline`` is ``studies/budget/pads_baseline.yaml`` of the checkout (or
of the installed package's data, ``pads_models.data``).  ``builtin_studies()`` lists them
(``pads studies list``), ``copy_builtin`` writes one where it can be edited, and ``shown``
(``pads_models.data``'s, below every layer that shows a path) turns a study's path into what
a user reads: ``builtin:NAME``, or a path relative to the working folder."""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from pathlib import Path

import yaml

from pads_models.data import BUILTIN_PREFIX, STUDIES, builtin_name
from pads_models.data import shown as shown  # re-exported, as shown_in
from pads_models.data import shown_in as shown_in
from pads_models.errors import PadsError

SYSTEMS = "systems"  # the folder of the built-in systems (pads-system/1 files)
_SCHEMA = re.compile(r"^pads-([a-z]+(?:-[a-z]+)*)/\d+$")
_SafeLoader = yaml.CSafeLoader if yaml.__with_libyaml__ else yaml.SafeLoader


def _shipped(relative: str) -> Path | None:
    """The shipped file at ``relative`` (inside the studies folder), or None."""
    parts = Path(relative).parts
    if not relative or Path(relative).is_absolute() or ".." in parts:
        return None
    path = (STUDIES / relative).resolve()
    return path if path.is_file() and STUDIES.resolve() in path.parents else None


def _bare(name: str) -> str:
    """``builtin:simulate/geo_baseline.yaml`` -> ``simulate/geo_baseline.yaml``."""
    return str(name).strip().removeprefix(BUILTIN_PREFIX).strip()


def builtin_study(name: str) -> Path:
    """The file of a built-in study by its name (``simulate/geo_baseline``, with or without
    ``builtin:`` and ``.yaml``)."""
    relative = _bare(name).removesuffix(".yaml")
    path = _shipped(f"{relative}.yaml")
    if path is None:
        raise PadsError(f"{BUILTIN_PREFIX}{relative}: no such built-in study{_closest(relative)}")
    return path


def builtin_file(name: str) -> Path:
    """A built-in study, or a file shipped beside one (``availability/iss_2008.tle``)."""
    relative = _bare(name)
    if Path(relative).suffix in ("", ".yaml"):
        return builtin_study(relative)
    path = _shipped(relative)
    if path is None:
        raise PadsError(
            f"{BUILTIN_PREFIX}{relative}: no such file among the built-in studies "
            "(pads studies list shows them)"
        )
    return path


def _closest(relative: str) -> str:
    names = builtin_names()
    close = difflib.get_close_matches(relative, names, n=3, cutoff=0.8)
    if not close:  # the right file name in another folder
        last = relative.rsplit("/", 1)[-1]
        close = [n for n in names if n.rsplit("/", 1)[-1] == last]
    if close:
        return f" (did you mean {', '.join(BUILTIN_PREFIX + n for n in close[:3])}?)"
    return " (pads studies list shows them)"


def builtin_names() -> list[str]:
    """Every built-in study, as ``kind-folder/name`` (not the systems they read)."""
    return sorted(
        p.relative_to(STUDIES).with_suffix("").as_posix()
        for p in STUDIES.rglob("*.yaml")
        if p.relative_to(STUDIES).parts[0] not in ("baselines", SYSTEMS)
    )


def builtin_system_names() -> list[str]:
    """Every built-in system (``pads-system/1``), as ``systems/name``."""
    return sorted(f"{SYSTEMS}/{p.stem}" for p in (STUDIES / SYSTEMS).glob("*.yaml"))


def builtin_system(name: str) -> Path:
    """The file of a built-in system by its name (``systems/pads_1977``, with or without
    ``builtin:`` and ``.yaml``)."""
    relative = _bare(name).removesuffix(".yaml")
    path = _shipped(f"{relative}.yaml") if relative.startswith(f"{SYSTEMS}/") else None
    if path is None:
        names = builtin_system_names()
        close = difflib.get_close_matches(relative, names, n=1, cutoff=0.6)
        hint = f"did you mean {BUILTIN_PREFIX}{close[0]}?" if close else "built-in systems: "
        hint += "" if close else ", ".join(BUILTIN_PREFIX + n for n in names)
        raise PadsError(f"{BUILTIN_PREFIX}{relative}: no such built-in system ({hint})")
    return path


def missing_hint(path: Path | str) -> str:
    """For a missing path under a ``studies/`` folder (an example run outside a clone), what
    pads ships under that name: ``" (the built-in of that name: builtin:NAME)"`` (a study or a
    file beside one, such as a TLE), or ``""``."""
    parts = Path(path).parts
    if "studies" not in parts:
        return ""
    rest = parts[len(parts) - parts[::-1].index("studies") :]
    if not rest or ".." in rest:
        return ""
    target = STUDIES.joinpath(*rest)
    relative = "/".join(rest)
    if target.suffix == ".yaml" and target.is_file() or target.is_dir():
        return f" (the built-in of that name: {BUILTIN_PREFIX}{relative.removesuffix('.yaml')})"
    if target.is_file():
        return f" (the built-in file of that name: {BUILTIN_PREFIX}{relative})"
    return ""


# --------------------------------------------------------------------------- listing, copying


@dataclass(frozen=True)
class BuiltinStudy:
    """A built-in study: its ``name`` (``builtin:NAME`` loads it), kind and title."""

    name: str
    kind: str
    title: str


def builtin_studies() -> list[BuiltinStudy]:
    """Every built-in study with its kind and title (a title its base gives, if its own
    file has none)."""
    return [describe(name) for name in builtin_names()]


def builtin_systems() -> list[BuiltinStudy]:
    """Every built-in system (``pads-system/1``; kind ``system``) with its title."""
    return [describe(name) for name in builtin_system_names()]


def describe(name: str) -> BuiltinStudy:
    """One built-in study's (or system's) name, kind and title."""
    path, kind, title = builtin_study(name), "", ""
    for _ in range(8):  # the shipped base chains are short
        doc = yaml.load(path.read_text(encoding="utf-8"), Loader=_SafeLoader) or {}
        match = _SCHEMA.match(str(doc.get("schema", "")))
        kind = kind or (match.group(1) if match else "")
        title = str(doc.get("title") or "")
        base = doc.get("base")
        if title or not isinstance(base, str):
            break
        path = builtin_study(base) if base.startswith(BUILTIN_PREFIX) else path.parent / base
    return BuiltinStudy(_bare(name).removesuffix(".yaml"), kind, title)


def builtin_text(name: str) -> str:
    """A built-in study's YAML as a copy of it needs it: the studies it names beside it (its
    ``base:``, an expectation's ``ratio_to:``) are named by their built-in names (``base:
    builtin:simulate/geo_baseline``), so the text runs from any folder; every other
    character as shipped.  A shipped data file (a TLE) as it is."""
    path = builtin_file(name)
    text = path.read_text(encoding="utf-8")
    if path.suffix != ".yaml":
        return text
    edits = []
    for node in _study_references(yaml.compose(text, Loader=_SafeLoader)):
        other = builtin_name(path.parent / node.value)
        if not node.value.startswith(BUILTIN_PREFIX) and other is not None:
            edits.append((node.start_mark.index, node.end_mark.index, BUILTIN_PREFIX + other))
    for start, end, replacement in sorted(edits, reverse=True):
        text = text[:start] + replacement + text[end:]
    return text


def _study_references(node) -> list:
    """The scalar nodes of a composed study that name another study file: ``base``,
    ``system`` and ``expectations.metrics[*].ratio_to``."""

    def get(mapping, key):
        if isinstance(mapping, yaml.MappingNode):
            return next((v for k, v in mapping.value if k.value == key), None)
        return None

    found = [get(node, "base"), get(node, "system")]
    metrics = get(get(node, "expectations"), "metrics")
    if isinstance(metrics, yaml.SequenceNode):
        found += [get(m, "ratio_to") for m in metrics.value]
    return [n for n in found if isinstance(n, yaml.ScalarNode)]


def companions(name: str) -> list[str]:
    """The shipped files other than studies that a built-in study names beside it (the TLE
    file of ``availability/tle_iss``), as names ``copy_builtin`` takes."""
    path = builtin_file(name)
    if path.suffix != ".yaml":
        return []
    found = []

    def visit(value):
        if isinstance(value, dict):
            for v in value.values():
                visit(v)
        elif isinstance(value, list):
            for v in value:
                visit(v)
        elif isinstance(value, str) and not value.endswith(".yaml") and len(value) < 256:
            other = builtin_name(path.parent / value)
            if other is not None and (path.parent / value).is_file():
                found.append(other)

    visit(yaml.load(path.read_text(encoding="utf-8"), Loader=_SafeLoader))
    return sorted(set(found))


def copy_builtin(
    name: str, dest: Path | str | None = None, *, force: bool = False, db=None
) -> Path:
    """Write a built-in study (``builtin_text``) or a shipped data file to ``dest`` (a file,
    or a folder to write it in; default: its own name in the working folder) and return the
    path written, as every writer of pads writes a file a user names (``pads_models.outputs``): an
    existing regular file is replaced only with ``force``, a folder, a link, a device or a
    pipe never, nothing inside the study database ``db`` (PadsError; EnvironmentRefused if
    the disk refuses: nothing written either way)."""
    source = builtin_file(name)
    target = Path(source.name) if dest is None else Path(dest)
    if target.is_dir() and not target.is_symlink():
        target = target / source.name
    from pads_models.outputs import write_output

    write_output(target, builtin_text(name), force=force, db=db)
    return target
