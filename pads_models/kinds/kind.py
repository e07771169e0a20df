"""What the registry knows of a kind of study."""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType
from typing import Callable


@dataclass(frozen=True)
class Kind:
    """A kind of study.  Its module (``module()``, imported on first use, so that listing
    the kinds costs nothing) holds ``schema()`` (the pydantic class of the study file),
    ``run(study, sink, *, execution, progress, **options)`` and its typed result class
    ``RESULT``."""

    name: str  # "simulation": the schema's pads-<name>/<version>, the
    #                                 run ids' and manifests' kind; lower-case words joined
    #                                 by '-' ("flight-software")
    command: str  # "simulate": the pads subcommand that runs it
    help: str  # one line, for `pads --help`
    module: Callable[[], ModuleType]
    options: tuple[str, ...] = ()  # run options (recorded with a run)
    tables: tuple[str, ...] = ()  # the Parquet tables its runs may hold (query views)
    versions: tuple[int, ...] = (1,)
    reads: tuple[str, ...] = ()  # other kinds whose study files it runs as they are

    @property
    def identifier(self) -> str:
        """The name as a Python and SQL identifier ('-' as '_'): the kind's modules
        (``pads_models.kinds.<identifier>``, ``pads_cli.commands.<identifier>``) and the
        prefix of its query views (``flight_software_sizing``)."""
        return self.name.replace("-", "_")

    def schema(self) -> type:
        return self.module().schema()

    @property
    def run(self) -> Callable:
        return self.module().run

    @property
    def result(self) -> type:
        return self.module().RESULT

    def overlay(self, runs: list, path: str) -> None:
        """One PNG overlaying stored runs of this kind (``pads compare``)."""
        from pads_models.render import overlay

        overlay.overlay(self.name, runs, path)
