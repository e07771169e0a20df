"""Python's cyclic garbage collector while a command starts.

Starting a command (importing the library, building the study schemas, reading the study)
makes some 80 000 objects the collector tracks and frees almost none, yet it walks them
some 140 times on the way: about 0.1 s of a command's 0.5-1 s
(``benchmarks/RESULTS-startup.md``).  The process's entry point pauses it; once the study is
read, ``ready`` moves what start-up made out of the collector's sight (``gc.freeze``) and
turns it back on, so the analysis runs with a collector that walks only what the analysis
makes.  A command that reads no study (the database tools) is made ready before it runs.
In-process callers (tests, a notebook) never pause it and are left as they are.
"""

from __future__ import annotations

import gc

_paused = False


def pause() -> None:
    """Stop cyclic collection until ``ready`` (the process's entry point only)."""
    global _paused
    if gc.isenabled():
        gc.disable()
        _paused = True


def ready() -> None:
    """Start-up is over: freeze what it made and collect again (a no-op unless paused)."""
    global _paused
    if _paused:
        _paused = False
        gc.freeze()
        gc.enable()
