"""Shell completion (click's ``_PADS_COMPLETE``; README "Shell completion"): study files and
built-in studies (``pads studies show`` their names), ``--orbit`` names, run ids of the
database ``--db`` or ``$PADS_DB`` names.
A completer never raises and never writes: it lists what is there, or nothing."""

from __future__ import annotations

import os

from click.shell_completion import CompletionItem

ORBITS = ("geo", "leo-sso", "equatorial", "kepler", "tle")
BUILTIN = "builtin:"


FOLDER = {"servo-design": "servo"}  # a command's built-in studies folder, if not its name


def study(ctx, param, incomplete: str) -> list[CompletionItem]:
    """``builtin:NAME`` (the command's own built-in studies) once the word starts like it,
    the shell's file completion otherwise."""
    if incomplete and BUILTIN.startswith(incomplete[: len(BUILTIN)]):
        from pads_models.study.builtin import builtin_names

        names = [BUILTIN + n for n in builtin_names() if (BUILTIN + n).startswith(incomplete)]
        folder = FOLDER.get(ctx.info_name, ctx.info_name) + "/"
        own = [n for n in names if n[len(BUILTIN) :].startswith(folder)]
        return [CompletionItem(n) for n in own or names]
    return [CompletionItem(incomplete, type="file")]


def builtin_name(ctx, param, incomplete: str) -> list[CompletionItem]:
    """Names of the built-in studies (``pads studies show <TAB>``), with or without
    ``builtin:``."""
    from pads_models.study.builtin import builtin_names

    prefix = BUILTIN if incomplete.startswith(BUILTIN) else ""
    return [
        CompletionItem(prefix + n) for n in builtin_names() if (prefix + n).startswith(incomplete)
    ]


def orbit(ctx, param, incomplete: str) -> list[CompletionItem]:
    return [CompletionItem(o) for o in ORBITS if o.startswith(incomplete)]


def run_id(ctx, param, incomplete: str) -> list[CompletionItem]:
    """Run folders of the database, newest first (plain directories only)."""
    from pads_models.db.store import resolve_db

    try:
        runs = resolve_db(ctx.params.get("db")) / "runs"
        with os.scandir(runs) as entries:
            names = [
                e.name
                for e in entries
                if e.name.startswith(incomplete) and e.is_dir(follow_symlinks=False)
            ]
    except (OSError, ValueError):
        return []
    return [CompletionItem(n) for n in sorted(names, reverse=True)]
