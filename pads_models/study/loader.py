"""Study files: read, merge a ``base:``, apply ``--set`` overrides, resolve ``$parameter``
references and validate into frozen pydantic objects.

A study file is YAML with a ``schema: pads-<kind>/<version>`` line.  Every problem becomes a
``StudyError`` naming the file, the line, the key path and what was expected.  The *resolved
study* (after base merge and overrides, with ``$`` references kept) is what a run records; its
sha256 identifies it.
"""

from __future__ import annotations

import copy
import difflib
import hashlib
import importlib
import json
import os
import re
import sys
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path

import yaml
from pydantic import BaseModel, ValidationError

from pads_models.errors import PadsError, StudyError
from pads_models.study.builtin import (
    BUILTIN_PREFIX,
    builtin_name,
    builtin_study,
    builtin_system,
    missing_hint,
)
from pads_models.study.files import read_text_file
from pads_models.study.schemas.common import SourceFloat
from pads_models.units import clip

_SCHEMA = re.compile(r"^pads-([a-z]+(?:-[a-z]+)*)/(\d+)$")  # pads-flight-software/1
_REF = re.compile(r"^\$([A-Za-z_][A-Za-z0-9_]*)$")
MAX_BASE_DEPTH = 8
MAX_DEPTH = 64  # nesting levels of a YAML document
MAX_VALUES = 200_000  # values of a document with its aliases expanded
# what a run's manifest records of a study stays small (the reader refuses more than 16 MiB)
MAX_TITLE_CHARS = 200
MAX_DESCRIPTION_CHARS = 10_000
MAX_OVERRIDE_CHARS = 10_000  # one NAME=VALUE text
MAX_OVERRIDES = 1_000
MAX_OVERRIDES_CHARS = 100_000  # all of them


class _Loader(yaml.CSafeLoader if yaml.__with_libyaml__ else yaml.SafeLoader):
    """Safe loader that refuses duplicate keys and keeps the text of floats."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if not isinstance(key, str):
                hint = (
                    " (YAML reads yes/no/on/off as true/false: quote it)"
                    if isinstance(key, bool)
                    else ""
                )
                raise yaml.constructor.ConstructorError(
                    None, None, f"a key must be text, got {key!r}{hint}", key_node.start_mark
                )
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key '{key}'", key_node.start_mark
                )
            seen.add(key)
        return super().construct_mapping(node, deep=deep)

    def construct_yaml_float(self, node):
        text = self.construct_scalar(node)
        if ":" in text:  # YAML 1.1 base 60 ('190:20:30'): keep the text
            return text
        return SourceFloat(super().construct_yaml_float(node), text)

    def construct_yaml_int(self, node):
        text = self.construct_scalar(node)
        if ":" in text:  # '10:30' is a clock time, not 630 (YAML 1.1 base 60)
            return text
        return super().construct_yaml_int(node)


_Loader.add_constructor("tag:yaml.org,2002:float", _Loader.construct_yaml_float)
_Loader.add_constructor("tag:yaml.org,2002:int", _Loader.construct_yaml_int)
# dates stay text for the schema to read (an impossible date is then a located StudyError)
_Loader.add_constructor(
    "tag:yaml.org,2002:timestamp", yaml.constructor.SafeConstructor.construct_scalar
)


def _line_map(node, path=(), out=None) -> dict[tuple, int]:
    """Key path -> 1-based line of every node of a composed YAML document."""
    out = {} if out is None else out
    out[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            key = key_node.value
            _line_map(value_node, path + (key,), out)
            out[path + (key,)] = key_node.start_mark.line + 1
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _line_map(item, path + (i,), out)
    return out


def _check_size(node, file: str) -> None:
    """Refuse a document nested deeper than MAX_DEPTH, an alias used inside itself, or one
    that expands to more than MAX_VALUES values (aliases count each time they are used)."""
    sizes: dict[int, int] = {}
    open_nodes: set[int] = set()

    def size(n, depth: int) -> int:
        if id(n) in sizes:
            return sizes[id(n)]
        if id(n) in open_nodes:
            raise StudyError(
                file,
                "an alias is used inside its own anchor (a recursive document)",
                line=n.start_mark.line + 1,
            )
        if depth > MAX_DEPTH:
            raise StudyError(
                file, f"nested more than {MAX_DEPTH} levels deep", line=n.start_mark.line + 1
            )
        open_nodes.add(id(n))
        children = (
            [c for pair in n.value for c in pair]
            if isinstance(n, yaml.MappingNode)
            else n.value
            if isinstance(n, yaml.SequenceNode)
            else []
        )
        total = 1 + sum(size(c, depth + 1) for c in children)
        open_nodes.discard(id(n))
        if total > MAX_VALUES:
            raise StudyError(
                file,
                f"expands to more than {MAX_VALUES} values (aliases "
                "count every time they are used)",
            )
        sizes[id(n)] = total
        return total

    size(node, 0)


def check_data(data, file: str, where: str = "") -> None:
    """The limits of a YAML document, for Python data given instead (a mapping to load, an
    override's value): nested at most MAX_DEPTH levels, at most MAX_VALUES values (a mapping
    or list counts every time it is used), no mapping or list inside itself, text keys, text
    that is Unicode."""
    sizes: dict[int, int] = {}
    open_ids: set[int] = set()

    def refuse(message: str, path: tuple):
        return StudyError(file, message, where or clip(path_text(path), 100))

    def size(value, depth: int, path: tuple) -> int:
        if isinstance(value, str):
            _check_unicode(value, file, where or clip(path_text(path), 100))
        if not isinstance(value, (dict, list, tuple)):
            return 1
        if id(value) in sizes:
            return sizes[id(value)]
        if id(value) in open_ids:
            raise refuse("a mapping or list is used inside itself (a recursive document)", path)
        if depth > MAX_DEPTH:
            raise refuse(f"nested more than {MAX_DEPTH} levels deep", ())
        open_ids.add(id(value))
        total = 1
        items = value.items() if isinstance(value, dict) else enumerate(value)
        for key, item in items:
            if isinstance(value, dict) and not isinstance(key, str):
                raise refuse(f"a key must be text, got {clip(repr(key))}", path)
            if isinstance(value, dict):
                _check_unicode(key, file, where or clip(path_text(path), 100))
            total += size(item, depth + 1, path + (key,)) + isinstance(value, dict)
            if total > MAX_VALUES:
                raise refuse(
                    f"expands to more than {MAX_VALUES} values (a mapping or list "
                    "counts every time it is used)",
                    (),
                )
        open_ids.discard(id(value))
        sizes[id(value)] = total
        return total

    size(data, 0, ())


def _check_unicode(text: str, file: str, where: str = "") -> None:
    """Refuse text holding a lone surrogate: a byte that was not UTF-8 where it was typed (a
    command line decodes such bytes so), which no file or table could store."""
    try:
        text.encode("utf-8")
    except UnicodeEncodeError as exc:
        raise StudyError(
            file,
            f"not UTF-8 text (character {exc.start + 1} is the byte {text[exc.start]!r})",
            where,
        ) from None


def parse_yaml_text(text: str, file: str) -> tuple[object, dict[tuple, int]]:
    """Parse one YAML document; returns (data, line map).  Every failure is a one-line
    StudyError (a control character, a malformed document, one too large or too deep, a
    number too long to convert, text that is not Unicode)."""
    _check_unicode(text, file)
    try:
        loader = _Loader(text)
    except yaml.reader.ReaderError as exc:
        raise StudyError(
            file,
            f"malformed YAML: unacceptable character #x{exc.character:04x} "
            "(control characters are not allowed)",
            line=text[: exc.position].count("\n") + 1,
        ) from None
    try:
        node = loader.get_single_node()
        if node is None:
            return None, {}
        _check_size(node, file)
        return loader.construct_document(node), _line_map(node)
    except RecursionError:
        raise StudyError(file, f"nested more than {MAX_DEPTH} levels deep") from None
    except yaml.reader.ReaderError as exc:
        raise StudyError(
            file,
            f"malformed YAML: unacceptable character #x{exc.character:04x} "
            "(control characters are not allowed)",
        ) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or exc.context or "malformed YAML"
        if exc.context and exc.context_mark and exc.problem:
            problem += f" ({exc.context} at line {exc.context_mark.line + 1})"
        raise StudyError(
            file,
            f"malformed YAML: {' '.join(problem.split())}",
            line=mark.line + 1 if mark else None,
        ) from None
    except yaml.YAMLError as exc:
        raise StudyError(file, f"malformed YAML: {' '.join(str(exc).split())}") from None
    except ValueError as exc:  # an integer of thousands of digits
        text = str(exc)
        if "integer string conversion" in text:
            text = f"an integer of more than {sys.get_int_max_str_digits()} digits"
        raise StudyError(file, f"malformed YAML: {' '.join(text.split())[:200]}") from None
    finally:
        if "loader" in locals():
            loader.dispose()


def path_text(path: tuple) -> str:
    """('elements', 2, 'rate') -> 'elements[2].rate'."""
    out = ""
    for item in path:
        out += f"[{item}]" if isinstance(item, int) else (f".{item}" if out else str(item))
    return out


def canonical_json(doc: object) -> str:
    return json.dumps(doc, sort_keys=True, separators=(",", ":"), ensure_ascii=False, default=str)


def sha256_of(doc: object) -> str:
    return hashlib.sha256(canonical_json(doc).encode()).hexdigest()


# --------------------------------------------------------------------------- the study


class Override(typing.NamedTuple):
    """One override: a key path or parameter ``name``, its ``value``, the ``NAME=VALUE``
    ``text`` a run records, and its ``origin`` as messages name it (``--set NAME=VALUE``
    from the command line, ``overrides['run.runs']`` from Python)."""

    name: str
    value: object
    text: str
    origin: str

    @property
    def where(self) -> str:
        """The override as the key path of a message about the key it names."""
        return f"--set {self.name}" if self.origin.startswith("--set ") else self.origin


def override_text(name: str, value) -> str:
    """The ``NAME=VALUE`` text of a typed override; it parses back to ``value``."""
    return f"{name}={value if isinstance(value, str) else json.dumps(value)}"


def overrides_of(overrides, file: str, origin: str = "overrides") -> tuple[Override, ...]:
    """Overrides given as ``{name: value}``, ``[(name, value)]`` or ``["NAME=VALUE"]`` texts
    (values parsed as YAML), typed.  ``origin`` is what they are called in messages: the
    argument's name (``overrides['run.runs']``, ``overrides[0]``), or ``--set`` (each is
    ``--set NAME=VALUE``).  Values and texts are held to the limits of a study file."""
    if overrides is None:
        return ()
    if isinstance(overrides, Mapping):
        for key in overrides:
            if not isinstance(key, str):
                raise StudyError(file, f"a name must be text, got {clip(repr(key))}", origin)
        items = [(f"{origin}[{k!r}]", (k, v)) for k, v in overrides.items()]
    elif isinstance(overrides, str):
        items = [(origin, overrides)]
    elif isinstance(overrides, (list, tuple)):
        items = [(f"{origin}[{i}]", item) for i, item in enumerate(overrides)]
    else:
        raise StudyError(
            file,
            "expected a mapping of name: value, NAME=VALUE texts or (name, "
            f"value) pairs, got {clip(repr(overrides))}",
            origin,
        )
    if len(items) > MAX_OVERRIDES:
        raise StudyError(file, f"{len(items):,} overrides; at most {MAX_OVERRIDES:,}", origin)
    out = []
    for where, item in items:
        if isinstance(item, Override):
            out.append(item)
            continue
        if isinstance(item, str):
            _check_override_text(item, file, origin, where)
            name, value = parse_override(item, file, "--set" if origin == "--set" else where)
            text = item
        elif isinstance(item, (tuple, list)) and len(item) == 2 and isinstance(item[0], str):
            name, value = item
            check_data(value, file, where)
            try:
                text = override_text(name, value)
            except (TypeError, ValueError):
                raise StudyError(
                    file,
                    "expected text, a number, true/false, null, a list or a "
                    f"mapping, got {clip(repr(value))}",
                    where,
                ) from None
            _check_override_text(text, file, origin, where)
        else:
            raise StudyError(
                file,
                f"expected NAME=VALUE text or a (name, value) pair, got {clip(repr(item))}",
                where,
            )
        out.append(Override(name, value, text, f"--set {text}" if origin == "--set" else where))
    total = sum(len(o.text) for o in out)
    if total > MAX_OVERRIDES_CHARS:
        raise StudyError(
            file,
            f"{total:,} characters of overrides; at most {MAX_OVERRIDES_CHARS:,} in all",
            origin,
        )
    return tuple(out)


def _check_override_text(text: str, file: str, origin: str, where: str) -> None:
    if len(text) > MAX_OVERRIDE_CHARS:
        at = f"--set {text.partition('=')[0].strip()}" if origin == "--set" else where
        raise StudyError(
            file,
            f"{len(text):,} characters; an override is at most {MAX_OVERRIDE_CHARS:,}",
            clip(at, 100),
        )


@dataclass(frozen=True)
class Study:
    """A validated study.  ``model`` is the typed (pydantic) object, in SI units;
    ``document`` the resolved study (base merged, overrides applied, ``$`` references kept),
    which a run records and whose sha256 identifies it; ``overrides`` the ``NAME=VALUE``
    texts applied; ``references`` {key path: parameter name} of every ``$name`` use.
    ``sweep`` and ``expectations`` are the file's sections of those names, parsed
    (``pads_models.study.sweep``, ``pads_models.study.expectations``); ``sections`` holds them
    as written.  The kinds read the files a study names through its methods (``sky``,
    ``load_catalog``, ``simulation_setting``), the pydantic ``model``'s methods convert it to
    the library's inputs: nothing below the study layer imports it."""

    file: str
    kind: str
    version: int
    document: dict
    model: BaseModel
    overrides: tuple[str, ...] = ()
    lines: dict = field(default_factory=dict, repr=False, compare=False)
    merged: dict = field(default_factory=dict, repr=False, compare=False)
    typed_overrides: tuple = field(default=(), repr=False, compare=False)
    references: dict = field(default_factory=dict, repr=False, compare=False)
    sections: dict = field(default_factory=dict, repr=False, compare=False)
    sweep: object = field(default=None, repr=False, compare=False)
    expectations: object = field(default=None, repr=False, compare=False)
    system_source: str | None = field(default=None, repr=False, compare=False)
    system_replaced: bool = field(default=False, repr=False, compare=False)

    @property
    def what_if(self) -> bool:
        """Whether the study runs changed from its file: overrides, or its system replaced
        (``--system``); the budget's report check is then off."""
        return bool(self.overrides) or self.system_replaced

    @property
    def system(self):
        """The study's system (``pads_models.study.system.System``), or None."""
        doc = self.document.get("system")
        if not isinstance(doc, dict):
            return None
        return replace(validated(doc, self.file), source=self.system_source or "(recorded)")

    @property
    def name(self) -> str:
        return Path(self.file).stem

    @property
    def folder(self) -> Path:
        """Where the study's relative paths (catalogues, TLE files) resolve."""
        if self.file.startswith(BUILTIN_PREFIX):
            return builtin_study(self.file).parent
        return Path(self.file).parent

    @property
    def location(self) -> str:
        """Where the study was read, as a run records it: ``builtin:NAME`` (the same in any
        installation), or the file's absolute path."""
        if self.file.startswith(BUILTIN_PREFIX):
            return self.file
        return str(Path(self.file).resolve())

    @property
    def schema(self) -> str:
        return f"pads-{self.kind}/{self.version}"

    @property
    def sha256(self) -> str:
        return sha256_of(self.document)

    def sky(
        self,
        orbit,
        start: str | None,
        duration_s: float,
        catalog,
        tracker,
        exclusions,
        separation_rad: float | None = None,
        where: str = "orbit",
    ):
        """The epoch, orbit, catalogue and rules of these sections of the study, its files
        read relative to it (``environment.sky``)."""
        from pads_models.study import environment

        return environment.sky(
            self, orbit, start, duration_s, catalog, tracker, exclusions, separation_rad, where
        )

    def load_catalog(self, spec, key: str = "catalog.source"):
        """The star catalogue of a catalogue section and its label, errors naming ``key``
        (``environment.load_catalog``)."""
        from pads_models.study import environment

        return environment.load_catalog(self, spec, key)

    def simulation_setting(self, config, check=None):
        """A simulation or covariance study's environment for the library configuration
        ``config`` (``environment.simulation_setting``)."""
        from pads_models.study import environment

        return environment.simulation_setting(self, config, check)

    def __reduce__(self):
        """A study pickles as what it was validated from (the merged document, its lines and
        the overrides) and is validated again where it is unpickled: its pydantic model holds
        classes made at import (the budget's leaf models), which pickle cannot name."""
        rest = {
            "sections": self.sections,
            "sweep": self.sweep,
            "expectations": self.expectations,
            "system_source": self.system_source,
            "system_replaced": self.system_replaced,
        }
        fields = (self.file, self.kind, self.version, self.merged, self.lines)
        return _unpickled, (*fields, self.typed_overrides, rest)

    def with_overrides(self, overrides, origin: str = "--set") -> Study:
        """The same study with more overrides (``{name: value}``, pairs or ``NAME=VALUE``
        texts), re-validated; ``origin`` names them in messages (``overrides_of``).  The
        sections stay as written; ``pads_models.load_study`` and ``pads_models.override``
        parse them again."""
        more = overrides_of(overrides, self.file, origin)
        study = _resolve(
            self.file,
            self.kind,
            self.version,
            self.merged,
            self.lines,
            tuple(self.typed_overrides) + more,
        )
        return replace(
            study,
            sections=self.sections,
            system_source=self.system_source,
            system_replaced=self.system_replaced,
        )


def _unpickled(file, kind, version, merged, lines, overrides, rest: dict) -> Study:
    """A pickled study, validated again (``Study.__reduce__``)."""
    return replace(_resolve(file, kind, version, merged, lines, overrides), **rest)


def _read_document(
    path: Path, file: str, depth: int = 0, found: dict | None = None, replaced: bool = False
) -> tuple[dict, dict]:
    """Read a study document, merging its ``base:`` chain; returns (document, line map).
    ``file`` is the study's name in messages (its path, or ``builtin:NAME``).  A ``system:``
    name is read (beside the file that writes it) and replaced by the resolved system;
    ``found["system"]`` is then where it was read.  With ``replaced`` (``--system``) no
    ``system:`` name is read: the caller replaces it."""
    found = {} if found is None else found
    doc, lines = parse_yaml_text(read_text_file(path, label=file), file)
    if doc is None:
        raise StudyError(file, "empty study file")
    if not isinstance(doc, dict):
        raise StudyError(
            file, f"expected a mapping of keys at the top level, got a {type(doc).__name__}", line=1
        )
    own_system = {} if replaced else _own_system(doc, lines, file, path.parent)
    if "base" not in doc:
        found.update(own_system)
        return doc, lines
    base_name = doc.pop("base")
    where = lines.get(("base",))
    if not isinstance(base_name, str) or not base_name.strip():
        raise StudyError(
            file, f"expected the path of a study file, got {base_name!r}", "base", where
        )
    if depth >= MAX_BASE_DEPTH:
        raise StudyError(file, f"more than {MAX_BASE_DEPTH} nested bases (a cycle?)", "base", where)
    base_path, base_file = _base_of(path, file, base_name.strip(), where)
    base, base_lines = _read_document(base_path, base_file, depth + 1, found, replaced)
    found.update(own_system)
    for own in ("sweep", "expectations"):  # a base's sweep and expectations are its own
        base.pop(own, None)
    if base.get("schema") != doc.get("schema") and not _reads(
        doc.get("schema"), base.get("schema")
    ):

        def kind(d):
            return f"a {d['schema']} study" if "schema" in d else "a file with no 'schema:' line"

        raise StudyError(
            file, f"base '{base_name}' is {kind(base)}, this file is {kind(doc)}", "base", where
        )
    merged = copy.deepcopy(base)
    merged_lines = {
        p: ln if isinstance(ln, tuple) else (base_file, ln) for p, ln in base_lines.items()
    }
    replacements = doc.pop("replace", [])
    for key, value in doc.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict) and key != "system":
            for sub_key in value:
                _forget(merged_lines, (key, sub_key))
            merged[key] = {**merged[key], **value}
        else:
            _forget(merged_lines, (key,))
            merged[key] = value
    merged_lines.update(
        {p: ln for p, ln in lines.items() if p[:1] not in (("base",), ("replace",))}
    )
    if not isinstance(replacements, list):
        raise StudyError(
            file, "expected a list of nodes with ids", "replace", lines.get(("replace",))
        )
    for i, node in enumerate(replacements):
        node_id = node.get("id") if isinstance(node, dict) else None
        found = _find_by_id(merged, node_id) if node_id else []
        if len(found) != 1:
            raise StudyError(
                file,
                f"no single node with id '{node_id}' in base '{base_name}'",
                f"replace[{i}].id",
                lines.get(("replace", i)),
            )
        container, key = found[0]
        target = _path_to(merged, container) + (key,)
        container[key] = node
        _forget(merged_lines, target)
        merged_lines.update(
            {target + p[2:]: ln for p, ln in lines.items() if p[:2] == ("replace", i)}
        )
    return merged, merged_lines


def _own_system(doc: dict, lines: dict, file: str, folder) -> dict:
    """A study's own ``system:`` name, read and replaced by the resolved system document;
    returns {"system": where it was read}, or {} (no name: none, or a recorded system)."""
    if "system" not in doc or isinstance(doc["system"], dict):
        return {}
    if doc["system"] is None:  # none (a base's system left out)
        return {"system": None}
    system = read_system(doc["system"], file, folder, "system", lines.get(("system",)))
    doc["system"] = system.document
    return {"system": system.source}


def _base_of(path: Path, file: str, base_name: str, where) -> tuple[Path, str]:
    """The file of a ``base:`` (beside the study, or ``builtin:NAME``) and its name in
    messages: ``builtin:NAME`` for a built-in, or a base beside a built-in."""
    if base_name.startswith(BUILTIN_PREFIX):
        try:
            base_path = builtin_study(base_name)
        except PadsError as exc:
            raise StudyError(file, exc.message, "base", where) from None
        return base_path, BUILTIN_PREFIX + builtin_name(base_path)
    base_path = path.parent / base_name
    if not base_path.exists():
        raise StudyError(
            file, f"no such study file '{base_path}'{missing_hint(base_path)}", "base", where
        )
    if not base_path.is_file():
        raise StudyError(file, f"'{base_path}' is not a regular file", "base", where)
    name = builtin_name(base_path) if file.startswith(BUILTIN_PREFIX) else None
    return base_path, BUILTIN_PREFIX + name if name else str(base_path)


def _forget(lines: dict, prefix: tuple) -> None:
    """Drop the line entries at and under ``prefix`` (a value the child file replaced)."""
    for p in [p for p in lines if p[: len(prefix)] == prefix]:
        del lines[p]


def _find_by_id(obj, node_id, out=None) -> list[tuple[object, object]]:
    """Every (container, key) whose value is a mapping with ``id == node_id``."""
    out = [] if out is None else out
    items = (
        obj.items() if isinstance(obj, dict) else enumerate(obj) if isinstance(obj, list) else ()
    )
    for key, value in items:
        if isinstance(value, dict) and value.get("id") == node_id:
            out.append((obj, key))
        _find_by_id(value, node_id, out)
    return out


SECTIONS = ("sweep", "expectations")  # parsed above the loader, not part of the study


def load_study(
    source,
    kind: str | None = None,
    overrides=(),
    folder=None,
    origin: str = "overrides",
    system=None,
    system_origin: str = "system",
) -> Study:
    """Load, merge, override, resolve and validate a study.  ``source`` is a path, a built-in
    name (``builtin:simulate/geo_baseline``), a mapping or YAML text; ``kind``, if given,
    is the kind the caller expects.  The ``sweep:`` and ``expectations:`` sections are kept as
    written in ``Study.sections``.  ``folder`` is where the relative paths of a mapping or
    YAML text resolve (default: the working folder); ``origin`` names the overrides in
    messages (``overrides_of``).  ``system`` (a system file, relative to the working folder,
    or ``builtin:NAME``) replaces the study's ``system:``; ``system_origin`` names it in
    messages (``--system`` from the command line)."""
    from pads_models.kinds import KINDS
    from pads_models.study.system import SCHEMA as SYSTEM_SCHEMA

    if kind is not None and kind not in KINDS:
        raise PadsError(f"kind: unknown kind {clip(repr(kind))} (kinds: {', '.join(KINDS)})")
    given = None
    if system is not None:  # read first: a bad --system is named before the study is read
        given = read_system(system, system_origin, None, "")
    file, doc, lines, system_source = _read_source(source, folder, replaced=given is not None)
    schema = doc.get("schema")
    if schema == SYSTEM_SCHEMA:
        raise StudyError(
            file,
            f"this is a {SYSTEM_SCHEMA} file (a design's hardware), not a study: give it "
            "as a study's system: or with --system",
            "schema",
            lines.get(("schema",)),
        )
    if given is not None:
        doc["system"], system_source = given.document, given.source
        _forget(lines, ("system",))
    expected = f"pads-{kind}/1" if kind else "pads-<kind>/1"
    if schema is None:
        raise StudyError(file, f"missing 'schema:' line (expected '{expected}')")
    match = _SCHEMA.match(schema) if isinstance(schema, str) else None
    if not match:
        raise StudyError(
            file,
            f"expected 'pads-<kind>/<version>' such as "
            f"'{'pads-budget/1' if kind is None else expected}', got "
            f"{schema!r}",
            "schema",
            lines.get(("schema",)),
        )
    found_kind, version = match.group(1), int(match.group(2))
    if found_kind not in KINDS:
        raise StudyError(
            file,
            f"unknown kind '{found_kind}' (kinds: {', '.join(KINDS)})",
            "schema",
            lines.get(("schema",)),
        )
    if kind is not None and found_kind in KINDS[kind].reads and version == 1:
        doc["schema"] = schema = f"pads-{kind}/1"  # e.g. a simulation study analysed as a
        found_kind = kind  # covariance: its expectations are
        doc.pop("expectations", None)  # the simulation's, left out
    if kind is not None and found_kind != kind:
        raise StudyError(
            file,
            f"this is a pads-{found_kind}/{version} study; "
            f"`pads {KINDS[kind].command}` takes pads-{kind}/1 (run it with "
            f"`pads {KINDS[found_kind].command}`)",
            "schema",
            lines.get(("schema",)),
        )
    if version not in KINDS[found_kind].versions:
        known = ", ".join(f"pads-{found_kind}/{v}" for v in KINDS[found_kind].versions)
        raise StudyError(
            file,
            f"unsupported version {schema!r} (this pads reads {known})",
            "schema",
            lines.get(("schema",)),
        )
    sections = {}
    for section in SECTIONS:
        if section in doc and doc[section] is None:
            raise StudyError(
                file, "empty section (remove it, or give its keys)", section, lines.get((section,))
            )
        if section in doc:
            sections[section] = doc.pop(section)
    study = _resolve(file, found_kind, version, doc, lines, overrides_of(overrides, file, origin))
    return replace(
        study, sections=sections, system_source=system_source, system_replaced=given is not None
    )


def _reads(schema, base_schema) -> bool:
    """Whether a study of ``schema`` may take a base of ``base_schema``: its kind runs
    studies of the base's kind (a covariance study on a simulation study, ``Kind.reads``)."""
    from pads_models.kinds import KINDS

    match, base = (_SCHEMA.match(str(x)) for x in (schema, base_schema))
    return bool(
        match and base and match.group(1) in KINDS and base.group(1) in KINDS[match.group(1)].reads
    )


def _read_source(source, folder, replaced: bool = False) -> tuple[str, dict, dict, str | None]:
    """(file label, document, line map, where its system was read) of any study source: a
    built-in is labelled ``builtin:NAME``, a file by its path as given.  With ``replaced``
    (``--system``) the study's own ``system:`` names are not read (``_read_document``)."""
    if folder is not None and not isinstance(folder, (str, os.PathLike)):
        raise PadsError(f"folder: expected the path of a folder, got {clip(repr(folder))}")
    found: dict = {}
    if isinstance(source, os.PathLike):  # a file, whatever its name holds
        file = os.fspath(source)
        return (file, *_read_document(Path(file), file, 0, found, replaced), found.get("system"))
    if isinstance(source, Mapping):
        label = str(Path(folder or ".") / "<study>")
        check_data(source, label)
        doc = copy.deepcopy(dict(source))
        own = {} if replaced else _own_system(doc, {}, label, folder)
        return label, doc, {}, own.get("system")
    if not isinstance(source, str):
        raise PadsError(
            "study: expected the path of a study file, builtin:NAME, a mapping "
            f"or YAML text, got {clip(repr(source))}"
        )
    if source.startswith(BUILTIN_PREFIX):
        path = builtin_study(source)
        label = BUILTIN_PREFIX + builtin_name(path)
        return (label, *_read_document(path, label, 0, found, replaced), found.get("system"))
    if "\n" in source or source.lstrip().startswith(("schema:", "{", "#", "base:")):
        label = str(Path(folder or ".") / "<study>")
        doc, lines = parse_yaml_text(source, label)
        doc = _mapping(doc, label)
        own = {} if replaced else _own_system(doc, lines, label, folder)
        return label, doc, lines, own.get("system")
    path = Path(source)
    return (source, *_read_document(path, source, 0, found, replaced), found.get("system"))


def _mapping(doc, file: str) -> dict:
    if doc is None:
        raise StudyError(file, "empty study")
    if not isinstance(doc, dict):
        raise StudyError(
            file, f"expected a mapping of keys at the top level, got a {type(doc).__name__}", line=1
        )
    if "base" in doc:
        raise StudyError(
            file,
            "a study given as text or a mapping cannot have a base: "
            "(write it to a file beside its base)",
            "base",
        )
    return doc


def study_from_document(document: dict, file: str, overrides=()) -> Study:
    """A study from a recorded resolved document (as a run stores it), re-validated; ``file``
    is where it was read from (relative paths resolve against its folder).  The recorded
    overrides are already in the document; applying them again changes nothing."""
    from pads_models.kinds import KINDS

    match = _SCHEMA.match(str(document.get("schema", "")))
    if not match or match.group(1) not in KINDS:
        raise StudyError(file, f"recorded study has no known schema ({document.get('schema')!r})")
    return _resolve(
        file, match.group(1), int(match.group(2)), document, {}, overrides_of(overrides, file)
    )


def _resolve(file, kind, version, merged, lines, overrides: tuple[Override, ...]) -> Study:
    from pads_models.kinds import KINDS

    doc = copy.deepcopy(merged)
    module, _, name = KINDS[kind].schema.partition(":")  # the kind's schema, by name
    cls = getattr(importlib.import_module(module), name)
    set_paths = {}  # key path -> the origin of what set it
    # the system's own overrides, then its sections beneath the study's, then the others
    for o in [o for o in overrides if o.name.startswith("system.")]:
        if not isinstance(doc.get("system"), dict):
            raise StudyError(
                file, "the study has no system (system: FILE|builtin:NAME, or --system)", o.where
            )
        set_paths[apply_override(doc, o.name, o.value, file, o.where)] = o.origin
    system = _study_system(doc, file, lines, set_paths)
    mismatch = getattr(cls, "system_mismatch", None)  # a kind's own refusal of its system
    if mismatch is not None and system is not None and (found := mismatch(doc, system)):
        raise StudyError(file, found[1], path_text(found[0]), lines.get(found[0]))
    taken = _take_sections(doc, cls, system) if system is not None else ()
    for o in [o for o in overrides if not o.name.startswith("system.")]:
        set_paths[apply_override(doc, o.name, o.value, file, o.where)] = o.origin
    adjust = getattr(KINDS[kind].module(), "after_overrides", None)
    if adjust is not None and set_paths:
        adjust(doc, set(set_paths))
    refs: dict[tuple, str] = {}
    resolved = resolve_references(doc, file, lines, refs, system)
    for name in taken:  # a null where the system gives a value: the schema's default
        resolved[name] = _without_nulls(resolved[name])
    for path, param in refs.items():
        set_paths.setdefault(path, set_paths.get(("parameters", param), f"${param}"))
    for key, most in (("title", MAX_TITLE_CHARS), ("description", MAX_DESCRIPTION_CHARS)):
        value = resolved.get(key)
        if isinstance(value, str) and len(value) > most:
            raise StudyError(
                file,
                f"{len(value):,} characters; a {key} has at most {most:,}"
                + _origins((key,), set_paths),
                key,
                lines.get((key,)),
            )
    title = resolved.get("title")
    if isinstance(title, str) and not title.isprintable():  # a newline, ESC, a bidi mark
        where = next(i for i, c in enumerate(title) if not c.isprintable())
        raise StudyError(
            file,
            f"expected one line of printable text, got {title[where]!r} at character "
            f"{where + 1}" + _origins(("title",), set_paths),
            "title",
            lines.get(("title",)),
        )
    try:
        model = cls.model_validate(resolved, context={"file": file})
    except ValidationError as exc:
        raise validation_study_error(exc, resolved, file, lines, cls, set_paths) from None
    return Study(
        file,
        kind,
        version,
        doc,
        model,
        tuple(o.text for o in overrides),
        lines,
        merged,
        tuple(overrides),
        refs,
    )


def _study_system(doc: dict, file: str, lines: dict, set_paths: dict):
    """The study's system (``pads_models.study.system.System``) as overrides left it,
    validated (a message names its key under ``system``), or None."""
    from pads_models.study.schemas.system import StudySystem
    from pads_models.study.system import System, derive_simulation

    if not isinstance(doc.get("system"), dict):
        return None

    def check(system: dict):
        try:
            return StudySystem.model_validate({"system": system}).system
        except ValidationError as exc:
            raise validation_study_error(
                exc, {"system": system}, file, lines, StudySystem, set_paths
            ) from None

    _refuse_stray_markers(doc["system"], file, lines, ("system",), set_paths)
    try:
        doc["system"], derived = derive_simulation(doc["system"], check)
    except ValueError as exc:
        sets = f" (with {', '.join(set_paths.values())})" if set_paths else ""
        raise StudyError(file, f"system.{exc}{sets}") from None
    return System(file, doc["system"], check(doc["system"]), sha256_of(doc["system"]), derived)


def _take_sections(doc: dict, cls: type, system) -> tuple[str, ...]:
    """The system's sections beneath the study's own (``system.sections_for``; a null of
    the study stays, so the document records it); returns the sections taken."""
    from pads_models.study.system import merge, sections_for

    taken = []
    for name, section in sections_for(cls, system).items():
        own = doc.get(name, {})
        if isinstance(own, dict):
            doc[name] = merge(section, own, drop_nulls=False)
            taken.append(name)
    return tuple(taken)


def _without_nulls(value):
    if isinstance(value, dict):
        return {k: _without_nulls(v) for k, v in value.items() if v is not None}
    return value


# --------------------------------------------------------------------------- systems


def read_system(name, file: str, folder=None, where: str = "system", line=None):
    """The system (``pads_models.study.system.System``) ``name``: a ``pads-system/1`` file,
    relative to ``folder``, or ``builtin:NAME``, with its ``base:`` chain merged (a key of a
    file over its base's, mappings key by key), validated; named by ``file``'s ``where``
    (``system`` of a study, or ``--system``) in messages."""
    name = os.fspath(name) if isinstance(name, os.PathLike) else name
    if not isinstance(name, str) or not name.strip():
        raise StudyError(
            file, f"expected a system file or builtin:NAME, got {clip(repr(name))}", where, line
        )
    path, label = _system_file(name.strip(), file, folder, where, line)
    doc, lines = _read_system(path, label, (path.resolve(),))
    return validated(doc, label, lines)


def validated(doc: dict, label: str, lines: dict | None = None):
    """A resolved system document, validated (``label`` names it in messages)."""
    from pads_models.study.schemas.system import SystemSpec
    from pads_models.study.system import System, derive_simulation

    def check(doc):
        try:
            return SystemSpec.model_validate(doc)
        except ValidationError as exc:
            raise validation_study_error(exc, doc, label, lines or {}, SystemSpec, {}) from None

    _refuse_stray_markers(doc, label, lines or {})
    try:
        doc, derived = derive_simulation(doc, check)
    except ValueError as exc:
        raise StudyError(label, str(exc)) from None
    return System(label, doc, check(doc), sha256_of(doc), derived)


def _refuse_stray_markers(
    doc: dict, label: str, lines: dict, prefix: tuple = (), set_paths: dict | None = None
) -> None:
    """A one-line error where a system writes ``derived`` for a value no model derives."""
    from pads_models.hardware import leaves

    for path in _derived_markers(doc):
        if path not in leaves.SIMULATION:
            key = prefix + tuple(path.split("."))
            origin = (set_paths or {}).get(key)
            raise StudyError(
                label,
                "the hardware models derive only "
                + ", ".join(leaves.SIMULATION)
                + (f" (from {origin})" if origin else ""),
                ".".join(key),
                lines.get(key),
            )


def _derived_markers(doc, path: str = ""):
    """The paths of a system document whose value is ``derived``."""
    from pads_models.study.system import DERIVED

    if isinstance(doc, dict):
        for key, value in doc.items():
            if isinstance(key, str):
                yield from _derived_markers(value, f"{path}.{key}" if path else key)
    elif doc == DERIVED:
        yield path


def _system_file(name: str, file: str, folder, where: str, line) -> tuple[Path, str]:
    if name.startswith(BUILTIN_PREFIX):
        try:
            path = builtin_system(name)
        except PadsError as exc:
            raise StudyError(file, exc.message, where, line) from None
        return path, BUILTIN_PREFIX + builtin_name(path)
    path = Path(folder or ".") / name
    if not path.exists():
        raise StudyError(file, f"no such system file '{path}'{missing_hint(path)}", where, line)
    if not path.is_file():
        raise StudyError(file, f"'{path}' is not a regular file", where, line)
    inside = builtin_name(path) if file.startswith(BUILTIN_PREFIX) else None
    return path, BUILTIN_PREFIX + inside if inside else str(path)


def _read_system(path: Path, label: str, chain: tuple) -> tuple[dict, dict]:
    """A system document with its ``base:`` chain merged, and its line map."""
    from pads_models.study.system import DERIVED, SCHEMA, merge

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
    if DERIVED in doc:
        raise StudyError(
            label,
            "pads records here the values it derived in a resolved system: a system file "
            "writes 'derived' as the value of a parameter (tracker.runout: derived)",
            DERIVED,
            lines.get((DERIVED,)),
        )
    if "base" not in doc:
        return doc, lines
    base_name = doc.pop("base")
    where = lines.get(("base",))
    if not isinstance(base_name, str) or not base_name.strip():
        raise StudyError(
            label, f"expected a system file or builtin:NAME, got {base_name!r}", "base", where
        )
    base_path, base_label = _system_file(base_name.strip(), label, path.parent, "base", where)
    if base_path.resolve() in chain:
        raise StudyError(
            label, f"base '{base_name.strip()}' is a base of itself (a cycle)", "base", where
        )
    if len(chain) > MAX_BASE_DEPTH:
        raise StudyError(label, f"more than {MAX_BASE_DEPTH} nested bases", "base", where)
    base, base_lines = _read_system(base_path, base_label, chain + (base_path.resolve(),))
    merged_lines = {
        p: ln if isinstance(ln, tuple) else (base_label, ln) for p, ln in base_lines.items()
    }
    merged_lines.update({p: ln for p, ln in lines.items() if p[:1] != ("base",)})
    return merge(base, doc), merged_lines


# --------------------------------------------------------------------------- overrides


def parse_override(text: str, file: str, where: str = "--set") -> tuple[str, object]:
    """'NAME=VALUE' -> (NAME, VALUE parsed as YAML, or the raw string if it is not YAML);
    an empty VALUE or ``null`` gives None.  ``where`` names the text in messages."""
    name, sep, raw = text.partition("=")
    name = name.strip()
    if not sep or not name:
        if where == "--set":
            raise StudyError(file, f"--set expects NAME=VALUE, got {clip(repr(text))}")
        raise StudyError(file, f"expected NAME=VALUE, got {clip(repr(text))}", where)
    _check_unicode(text, file, f"{where} {clip(name, 100)}" if where == "--set" else where)
    try:
        value, _ = parse_yaml_text(raw, file)
    except StudyError:
        value = raw
    return name, value


def apply_override(doc: dict, name: str, value, file: str, where: str | None = None) -> tuple:
    """Apply one override: a parameter name, or a dotted key path whose segments are keys,
    list indices or node ids (``gra_bias.rate`` finds the node with id ``gra_bias``); a
    missing top-level section is created (the schema then judges its keys).  The value
    None (``null``) removes a key, so its default applies.  Returns the key path set.
    ``where`` names the override in messages (default ``--set NAME``)."""
    where = clip(where or f"--set {name}", 100)
    if not isinstance(name, str) or not name.strip():
        raise StudyError(file, f"expected a key or parameter name, got {name!r}", where)
    if name == "system":
        raise StudyError(
            file, "the study's system is given with --system (or system: in the file)", where
        )
    if name.split(".")[0] in ("schema", "base", "replace", "sweep", "expectations"):
        raise StudyError(
            file,
            f"'{name.split('.')[0]}' is part of the file's structure, not a "
            "parameter: edit the file instead",
            where,
        )
    params = doc.get("parameters")
    if isinstance(params, dict) and name in params:
        params[name] = value
        return ("parameters", name)
    segments = name.split(".")
    container, path = doc, ()
    if segments[0] not in doc and len(segments) > 1:
        found = _find_by_id(doc, segments[0])
        if len(found) == 1:
            parent, key = found[0]
            container, path = parent[key], _path_to(doc, parent[key])
            segments = segments[1:]
        elif not found:  # a section the study leaves at its defaults
            doc[segments[0]] = {}
    for i, seg in enumerate(segments):
        last = i == len(segments) - 1
        if isinstance(container, dict):
            if last:
                if value is None:
                    container.pop(seg, None)
                else:
                    container[seg] = value
                return path + (seg,)
            if seg not in container:
                raise _unknown_segment(file, where, seg, path, container, params)
            container, path = container[seg], path + (seg,)
        elif isinstance(container, list):
            index = _list_index(container, seg)
            if index is None:
                raise StudyError(file, f"no item '{seg}' in the list at '{path_text(path)}'", where)
            if last:
                container[index] = value
                return path + (index,)
            container, path = container[index], path + (index,)
        else:
            raise StudyError(file, f"'{path_text(path)}' is a value, not a mapping", where)
    return path


def _path_to(doc, target, path=()) -> tuple:
    if doc is target:
        return path
    items = (
        doc.items() if isinstance(doc, dict) else enumerate(doc) if isinstance(doc, list) else ()
    )
    for key, value in items:
        found = _path_to(value, target, path + (key,))
        if found is not None:
            return found
    return None


def _list_index(items: list, seg: str) -> int | None:
    if seg.isdigit():
        return int(seg) if int(seg) < len(items) else None
    ids = [i for i, item in enumerate(items) if isinstance(item, dict) and item.get("id") == seg]
    return ids[0] if len(ids) == 1 else None


def _unknown_segment(file, where, seg, path, container, params) -> StudyError:
    choices = list(container)
    if not path and isinstance(params, dict):
        choices += list(params)
    close = difflib.get_close_matches(seg, choices, n=1)
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    scope = f"at '{path_text(path)}'" if path else "among the parameters or top-level keys"
    return StudyError(file, f"no key '{seg}' {scope}{hint}", where)


# --------------------------------------------------------------------------- references


def resolve_references(
    doc: dict, file: str, lines: dict, used: dict | None = None, system=None
) -> dict:
    """Replace every ``"$name"`` value outside ``parameters:`` by that parameter's value, and
    every ``"$system.PATH"`` by that value of the study's ``system``
    (``pads_models.study.system``; in ``parameters:``, in ``doc`` itself); ``used`` collects
    {key path: parameter name, or ``system.PATH``} of the substitutions."""
    from pads_models.study.system import SYSTEM_REF, system_value

    params = doc.get("parameters") or {}
    used = {} if used is None else used
    if not isinstance(params, dict):
        raise StudyError(
            file, "expected a mapping of name: quantity", "parameters", lines.get(("parameters",))
        )

    def of_system(value, path):
        if isinstance(value, str) and (m := SYSTEM_REF.match(value)):
            used[path] = f"system.{m.group(1)}"
            return system_value(system, m.group(1), file, path_text(path), lines.get(path))
        return value

    if params:  # a parameter's system value is recorded as its value (the budget's what-ifs)
        params = doc["parameters"] = {k: of_system(v, ("parameters", k)) for k, v in params.items()}

    def visit(obj, path):
        if isinstance(obj, dict):
            return {
                k: (v if path == () and k == "parameters" else visit(v, path + (k,)))
                for k, v in obj.items()
            }
        if isinstance(obj, list):
            return [visit(v, path + (i,)) for i, v in enumerate(obj)]
        if isinstance(obj, str) and SYSTEM_REF.match(obj):
            return of_system(obj, path)
        if isinstance(obj, str) and (m := _REF.match(obj)):
            if m.group(1) not in params:
                known = ", ".join(params) or "none defined"
                raise StudyError(
                    file,
                    f"unknown parameter '${m.group(1)}' (parameters: {known})",
                    path_text(path),
                    lines.get(path),
                )
            used[path] = m.group(1)
            return copy.deepcopy(params[m.group(1)])
        return obj

    return visit(doc, ())


# --------------------------------------------------------------------------- validation errors


def _data_path(loc: tuple, data) -> tuple:
    """Map a pydantic error location onto the document: drop union tags and validator names
    (segments that are not keys of the data), keep a final missing key."""
    path, node = (), data
    for i, item in enumerate(loc):
        if isinstance(node, dict) and item in node:
            path, node = path + (item,), node[item]
        elif isinstance(node, list) and isinstance(item, int) and item < len(node):
            path, node = path + (item,), node[item]
        elif i == len(loc) - 1 and isinstance(item, (str, int)):
            path = path + (item,)
    return path


def _field_names(cls: type, seen: set | None = None) -> set[str]:
    """Every field name of every pydantic model reachable from ``cls`` (for suggestions)."""
    seen = set() if seen is None else seen
    names: set[str] = set()

    def visit(tp):
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            if tp in seen:
                return
            seen.add(tp)
            for name, info in tp.model_fields.items():
                names.add(info.alias or name)
                visit(info.annotation)
        for arg in typing.get_args(tp):
            visit(arg)

    visit(cls)
    return names


def _origins(path: tuple, set_paths: dict) -> str:
    """' (from --set ...)' (or ``overrides['key']``, or ``$name``) for an error inside what
    an override or a $reference set (the innermost), or, above them, every override that
    changed something below (the references only if no override did)."""
    inside = [(p, o) for p, o in set_paths.items() if path[: len(p)] == p]
    if inside:
        return f" (from {clip(max(inside, key=lambda item: len(item[0]))[1], 200)})"
    below = [o for p, o in set_paths.items() if p[: len(path)] == path]
    chosen = [o for o in below if not o.startswith("$")] or below
    return f" (from {', '.join(clip(o, 200) for o in dict.fromkeys(chosen))})" if chosen else ""


def validation_study_error(exc: ValidationError, data, file, lines, cls, set_paths) -> StudyError:
    """The first pydantic error as a one-line StudyError."""
    errors = exc.errors(include_url=False)
    err = errors[0]
    path = _data_path(tuple(err["loc"]), data)
    kind, msg, got = err["type"], err["msg"], err.get("input")
    if kind == "missing":
        keys = [
            str(p[-1])
            for p in (_data_path(tuple(e["loc"]), data) for e in errors if e["type"] == "missing")
            if p[:-1] == path[:-1]
        ]
        keys = list(dict.fromkeys(keys))
        message = (
            f"missing required key '{keys[0]}'"
            if len(keys) == 1
            else "missing required keys " + ", ".join(f"'{k}'" for k in keys)
        )
    elif kind == "extra_forbidden":
        names = _field_names(cls)
        if len(path) == 1 and isinstance(data.get("parameters"), dict):
            names |= set(data["parameters"])  # a misspelt --set of a parameter
        close = difflib.get_close_matches(str(path[-1]), sorted(names - {str(path[-1])}), n=1)
        message = f"unknown key '{path[-1]}'" + (f" (did you mean '{close[0]}'?)" if close else "")
    else:
        message = re.sub(r"^(Value error|Assertion failed), ", "", msg)
        message = message.replace("Input should be", "expected")
        if kind not in ("value_error", "assertion_error") and not isinstance(got, (dict, list)):
            message += f", got {clip(repr(got))}"
    message = clip(message, 400) if len(message) > 400 else message
    message += _origins(path, set_paths)
    line = None
    for n in range(len(path), 0, -1):
        if path[:n] in lines:
            line = lines[path[:n]]
            break
    return StudyError(file, message, path_text(path), line)
