"""System files (``schema: pads-system/1``): the hardware of one design, read once and given
to a study of any kind.

A study names its system with ``system: FILE|builtin:NAME`` (``--system`` on the command
line replaces it).  The loader reads the system (merging its ``base:`` chain, every key of
the file over its base's, mappings key by key), validates it (``SystemSpec``) and puts the
resolved system document in place of the name, so a run's recorded study carries the
values it ran on.  A study then reads the system two ways:

- *sections*: each system section whose name is a section of the study's schema (a
  simulation's ``vehicle``, ``gyro``, ``tracker`` and ``flight``; an availability study's
  ``tracker``; a flight-software study's ``processor``) supplies the keys that section's
  schema has, beneath what the study writes there (the study's own value wins; ``null``
  in the study removes a system value, so the schema's default applies);
- *references*: ``$system.SECTION.KEY`` anywhere a ``$parameter`` may stand (a parameter's
  value included) is that value of the system, as the system file writes it (its unit).
"""

from __future__ import annotations

import copy
import re
import typing
from dataclasses import dataclass, field
from pathlib import Path

from pydantic import BaseModel, ValidationError

from pads_models.errors import PadsError, StudyError
from pads_models.study.builtin import BUILTIN_PREFIX, builtin_name, builtin_study, missing_hint
from pads_models.study.files import read_text_file

SCHEMA = "pads-system/1"
SYSTEM_REF = re.compile(r"^\$system\.([A-Za-z0-9_.]+)$")
MAX_BASE_DEPTH = 8
HEADER = ("schema", "title", "description")


@dataclass(frozen=True)
class System:
    """A validated system: ``source`` as named (``builtin:NAME`` or the path given),
    ``document`` the resolved system (base merged, values as written), ``model`` the typed
    ``SystemSpec`` (SI units)."""

    source: str
    document: dict
    model: BaseModel
    lines: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def sha256(self) -> str:
        from pads_models.study.loader import sha256_of

        return sha256_of(self.document)

    def value(self, path: str):
        """The value at the dotted ``path`` (``gyro.scale_factor``) as the system file (or its
        base) writes it, with its unit; KeyError if it writes none there."""
        node = self.document
        for key in path.split("."):
            if not isinstance(node, dict) or key not in node or key in HEADER:
                raise KeyError(path)
            node = node[key]
        return copy.deepcopy(node)


def merge(base: dict, over: dict, drop_nulls: bool = True) -> dict:
    """``over`` merged into ``base``: mappings key by key, any other value replaced; a None
    (``null``) in ``over`` removes the key (with ``drop_nulls``) or replaces it."""
    out = copy.deepcopy(base)
    for key, value in over.items():
        if value is None and drop_nulls:
            out.pop(key, None)
        elif isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value, drop_nulls)
        else:
            out[key] = copy.deepcopy(value)
    return out


def read_system(name, file: str, folder: Path | None, where: str = "system", line=None) -> System:
    """The system ``name`` (a file, relative to ``folder``, or ``builtin:NAME``), named by
    ``file``'s ``where`` (``system`` of a study, or ``--system``) in messages."""
    if not isinstance(name, str) or not name.strip():
        raise StudyError(file, f"expected a system file or builtin:NAME, got {name!r}", where, line)
    path, label = _locate(name.strip(), file, folder, where, line)
    doc, lines = _read(path, label, (path.resolve(),))
    return validated(doc, label, lines)


def validated(doc: dict, label: str, lines: dict | None = None) -> System:
    """A resolved system document, validated (``label`` names it in messages)."""
    from pads_models.study.loader import validation_study_error
    from pads_models.study.schemas.system import SystemSpec

    try:
        model = SystemSpec.model_validate(doc)
    except ValidationError as exc:
        raise validation_study_error(exc, doc, label, lines or {}, SystemSpec, {}) from None
    return System(label, doc, model, lines or {})


def _locate(name: str, file: str, folder, where: str, line) -> tuple[Path, str]:
    if name.startswith(BUILTIN_PREFIX):
        try:
            path = builtin_study(name)
        except PadsError as exc:
            raise StudyError(file, exc.message.replace("study", "system"), where, line) from None
        return path, BUILTIN_PREFIX + builtin_name(path)
    path = Path(folder or ".") / name
    if not path.exists():
        raise StudyError(file, f"no such system file '{path}'{missing_hint(path)}", where, line)
    if not path.is_file():
        raise StudyError(file, f"'{path}' is not a regular file", where, line)
    inside = builtin_name(path) if file.startswith(BUILTIN_PREFIX) else None
    return path, BUILTIN_PREFIX + inside if inside else str(path)


def _read(path: Path, label: str, chain: tuple) -> tuple[dict, dict]:
    """A system document with its ``base:`` chain merged, and its line map."""
    from pads_models.study.loader import parse_yaml_text

    doc, lines = parse_yaml_text(read_text_file(path, "system file", label), label)
    if not isinstance(doc, dict):
        what = "empty file" if doc is None else f"a {type(doc).__name__}"
        raise StudyError(label, f"expected a mapping of a {SCHEMA} file, got {what}", line=1)
    schema = doc.get("schema")
    if schema != SCHEMA:
        got = f"a {schema} study" if isinstance(schema, str) else "no 'schema:' line"
        raise StudyError(
            label,
            f"expected a system file ('schema: {SCHEMA}'), got {got}",
            "schema" if "schema" in doc else "",
            lines.get(("schema",)),
        )
    if "base" not in doc:
        return doc, lines
    base_name = doc.pop("base")
    where = lines.get(("base",))
    if not isinstance(base_name, str) or not base_name.strip():
        raise StudyError(
            label, f"expected a system file or builtin:NAME, got {base_name!r}", "base", where
        )
    base_path, base_label = _locate(base_name.strip(), label, path.parent, "base", where)
    if base_path.resolve() in chain:
        raise StudyError(
            label, f"base '{base_name.strip()}' is a base of itself (a cycle)", "base", where
        )
    if len(chain) > MAX_BASE_DEPTH:
        raise StudyError(label, f"more than {MAX_BASE_DEPTH} nested bases", "base", where)
    base, base_lines = _read(base_path, base_label, chain + (base_path.resolve(),))
    merged_lines = {
        p: ln if isinstance(ln, tuple) else (base_label, ln) for p, ln in base_lines.items()
    }
    merged_lines.update({p: ln for p, ln in lines.items() if p[:1] != ("base",)})
    return merge(base, doc), merged_lines


# --------------------------------------------------------------------------- a study's system


def sections_for(schema_cls: type[BaseModel], system: System) -> dict:
    """{section: {key: value}} of the system that a study of ``schema_cls`` takes: each
    system section that is a section of the study, restricted to the keys it has."""
    out = {}
    for name in system.document:
        info = schema_cls.model_fields.get(name)
        section = system.document[name]
        if name in HEADER or info is None or not isinstance(section, dict):
            continue
        models = [t for t in (info.annotation, *typing.get_args(info.annotation)) if _is_model(t)]
        if not models:
            continue
        fields = models[0].model_fields
        keys = {f.alias or k for k, f in fields.items()}
        taken = {k: v for k, v in section.items() if k in keys}
        if taken:
            out[name] = copy.deepcopy(taken)
    return out


def _is_model(tp) -> bool:
    return isinstance(tp, type) and issubclass(tp, BaseModel)


def system_value(system: System | None, path: str, file: str, where: str, line=None):
    """The value of a ``$system.PATH`` reference."""
    if system is None:
        raise StudyError(
            file,
            f"'$system.{path}' needs a system (give the study system: FILE|builtin:NAME, "
            "or --system)",
            where,
            line,
        )
    try:
        return system.value(path)
    except KeyError:
        raise StudyError(
            file,
            f"the system {system.source} writes no '{path}' (write it there, or base the "
            "system on builtin:systems/pads_1977, which writes every value)",
            where,
            line,
        ) from None
