"""Where the data shipped with pads lives: the built-in studies and the star catalogues;
and how a path is shown to a user (``shown``: ``builtin:NAME`` for a shipped study).

In a checkout (and an editable install) they are the top-level ``studies/`` and
``catalogs/`` folders, the source of truth; a wheel carries copies as package data under
``pads_models/_data/`` (pyproject.toml maps them there), found first when present.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
CHECKOUT = PACKAGE.parent
BUILTIN_PREFIX = "builtin:"
_ABSOLUTE = re.compile(r"(?<![\w.~-])/[^\s'\",{}\[\]]+")  # a POSIX path inside a text


def data_folder(name: str) -> Path:
    """The folder of shipped ``studies`` or ``catalogs``."""
    packaged = PACKAGE / "_data" / name
    return packaged if packaged.is_dir() else CHECKOUT / name


STUDIES = data_folder("studies")
PACKAGED = STUDIES.is_relative_to(PACKAGE)  # an installed pads' data, not a checkout's files


def builtin_name(path: Path | str) -> str | None:
    """The built-in name of a shipped file (a study without ``.yaml``), or None."""
    try:
        relative = Path(path).resolve().relative_to(STUDIES.resolve())
    except (ValueError, OSError, RuntimeError):
        return None
    name = relative.as_posix()
    return name.removesuffix(".yaml") if name != "." else None


def shown(path: Path | str) -> str:
    """A study's path as a user would like to read it: ``builtin:NAME`` for a built-in study
    (in a checkout, a path inside the working folder stays a path), relative to the working
    folder if inside it, else as it is."""
    text = str(path)
    if text.startswith(BUILTIN_PREFIX):
        return text
    try:
        resolved, cwd = Path(path).resolve(), Path.cwd()
        inside = cwd in resolved.parents
        name = builtin_name(resolved)
        if name is not None and (PACKAGED or not inside):
            return BUILTIN_PREFIX + name
        return os.path.relpath(resolved) if inside else text
    except (OSError, ValueError, RuntimeError):
        return text


def shown_in(text: str) -> str:
    """``text`` (an override such as ``orbit={type: tle, file: '/abs/x.tle'}``) with every
    absolute path in it ``shown``."""
    return _ABSOLUTE.sub(lambda m: shown(m.group()), text)
