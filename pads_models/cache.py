"""The user's cache folder of pads (``$XDG_CACHE_HOME/pads``, else ``~/.cache/pads``): the
compiled kernels (``jit``) and the memoised Computation row (``analyses.computation``).
Nothing there is a result of record: every entry is checked when read and recomputed when it
does not pass."""

from __future__ import annotations

import os
from pathlib import Path


def folder(name: str) -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "pads" / name
