"""What the registry knows of a kind of study."""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType
from typing import Callable


@dataclass(frozen=True)
class Kind:
    """A kind of study.  Its module (``module()``, imported on first use, so that listing
    the kinds costs nothing) holds ``run(study, sink, *, execution, progress, **options)``,
    its typed result class ``RESULT`` and, for stored runs, ``overlay(ax, entries)`` (draws
    them on one matplotlib Axes, returns the title); optionally ``requirement_rows(result)``
    (the requirements a stored result states), ``after_overrides(doc, paths)`` (the loader's
    adjustment of a study after ``--set``) and, for the kinds of ``beside``,
    ``against(other, result, other_result)`` and ``against_text(other, doc)``."""

    name: str  # "simulation": the schema's pads-<name>/<version>, the
    #                                 run ids' and manifests' kind; lower-case words joined
    #                                 by '-' ("flight-software")
    command: str  # "simulate": the pads subcommand that runs it
    help: str  # one line, for `pads --help`
    module: Callable[[], ModuleType]
    # "package.module:Class", the pydantic class of its study files: named, not imported,
    # since the study loader (above the kinds) validates them and the kinds read no study
    schema: str
    options: tuple[str, ...] = ()  # run options (recorded with a run)
    tables: tuple[str, ...] = ()  # the Parquet tables its runs may hold (query views)
    versions: tuple[int, ...] = (1,)
    reads: tuple[str, ...] = ()  # other kinds whose study files it runs as they are
    # its runs keep no figures and compute again in a fraction of a second: `pads report`
    # computes them again to show every figure of their result
    recompute_figures: bool = False
    beside: tuple[str, ...] = ()  # kinds `pads compare` sets a run of beside one of this

    @property
    def identifier(self) -> str:
        """The name as a Python and SQL identifier ('-' as '_'): the kind's modules
        (``pads_models.kinds.<identifier>``, ``pads_cli.commands.<identifier>``) and the
        prefix of its query views (``flight_software_sizing``)."""
        return self.name.replace("-", "_")

    @property
    def run(self) -> Callable:
        return self.module().run

    @property
    def result(self) -> type:
        return self.module().RESULT

    def overlay_figure(self, runs: list):
        """One matplotlib Figure overlaying stored runs of this kind (one run: its figure
        from the stored tables, for ``pads report``)."""
        from pads_models.render.overlay import figure

        return figure(self.module().overlay, runs)

    def overlay(self, runs: list, path: str) -> None:
        """One PNG overlaying stored runs of this kind (``pads compare``)."""
        from pads_models.render.tables import pyplot

        fig = self.overlay_figure(runs)
        fig.savefig(path)
        pyplot().close(fig)

    def requirements(self, result: dict) -> list[list]:
        """[requirement, value, limit, verdict] rows of the requirements a stored result
        (its result.json) states."""
        rows = getattr(self.module(), "requirement_rows", None)
        return [] if rows is None else rows(result)

    def against(self, other: str, result: dict, other_result: dict) -> dict:
        """A stored result of this kind beside one of kind ``other`` (in ``beside``)."""
        return self.module().against(other, result, other_result)

    def against_text(self, other: str, doc: dict) -> str:
        """``against``'s document as a table."""
        return self.module().against_text(other, doc)
