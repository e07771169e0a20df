"""Errors the library raises for its users: plain exceptions (no click), picklable so that a
worker process can raise one and the client re-raise it.

``PadsError`` is what a user can act on, in one line; ``exit_status`` is what the command
line exits with: 2 for bad input (a study file, an option, a missing file), 1 for an
environment that refused the work (a full disk, a read-only database).
"""

from __future__ import annotations

EXIT_BAD_INPUT = 2
EXIT_ENVIRONMENT = 1


class PadsError(Exception):
    """Bad input from the user: one line, no traceback."""

    exit_status = EXIT_BAD_INPUT

    def __init__(self, message: str):
        super().__init__(message)
        self.message = message

    def __str__(self) -> str:
        return self.message

    def __reduce__(self):
        return type(self), (self.message,)


class StudyError(PadsError):
    """An error located in a study file: ``file[:line]: key.path: message``.  ``line`` may be
    a (file, line) pair when the key came from a ``base:`` file."""

    def __init__(
        self, file: str, message: str, path: str = "", line: int | tuple[str, int] | None = None
    ):
        if isinstance(line, tuple):
            file, line = line
        where = f"{file}:{line}" if line else file
        super().__init__(f"{where}: {path}: {message}" if path else f"{where}: {message}")
        self.file, self.path, self.line, self.detail = file, path, line, message

    def __reduce__(self):
        return StudyError, (self.file, self.detail, self.path, self.line)


class EnvironmentRefused(PadsError):
    """The machine refused the work (no space, a read-only folder, a file too large)."""

    exit_status = EXIT_ENVIRONMENT
