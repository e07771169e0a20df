"""What the commands print: text with its control characters escaped or one JSON object on
stdout for scripts, notes and progress bars on stderr."""

from __future__ import annotations

import json
import math
import sys
from contextlib import contextmanager

import click

from pads_models.render.tables import printable


def echo(text: str) -> None:
    """Text on stdout, ``printable``: an escape sequence in a title, a name or an override
    (ESC, BEL, OSC, CSI) is shown as its escape, never sent to the terminal, piped or not."""
    click.echo(printable(text))


def emit_json(obj) -> None:
    """Exactly one JSON object on stdout (non-finite numbers become null; json.dumps writes
    control characters as \\u escapes)."""
    click.echo(json_text(obj))


def json_text(obj) -> str:
    """The JSON text ``emit_json`` prints."""
    try:
        return json.dumps(obj, indent=2, default=str, allow_nan=False)
    except ValueError:  # a NaN or infinity somewhere: walk and replace
        return json.dumps(_finite(obj), indent=2, default=str)


def _finite(obj):
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def saved_note(run_id: str | None, path=None) -> None:
    """Tell the user where the run went, on stderr (stdout stays clean for scripts)."""
    if run_id:
        click.echo(f"saved run {run_id}" + (f" in {path}" if path else ""), err=True)


@contextmanager
def progress_bar(label: str):
    """A ``progress(done, total)`` callback drawing a bar on stderr when it is a terminal
    (None otherwise), closed at the end."""
    if not sys.stderr.isatty():
        yield None
        return
    state = {"bar": None, "done": 0}

    def progress(done: int, total: int) -> None:
        if state["bar"] is None:
            state["bar"] = click.progressbar(length=total, label=label, file=sys.stderr)
            state["bar"].__enter__()
        state["bar"].update(done - state["done"])
        state["done"] = done

    try:
        yield progress
    finally:
        if state["bar"] is not None:
            state["bar"].__exit__(None, None, None)
