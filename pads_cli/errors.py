"""The library's errors as the command line shows them: one line on stderr (``pads: error:
...``, printable: no escape sequence reaches the terminal), the error's exit status (2 for bad
input), no traceback."""

from __future__ import annotations

import click

from pads_models.errors import PadsError
from pads_models.render.tables import printable


class CommandError(click.ClickException):
    """A PadsError on its way out of a command."""

    def __init__(self, error: PadsError):
        super().__init__(str(error))
        self.exit_code = error.exit_status

    def show(self, file=None) -> None:
        """One line: a control character, an escape sequence or a newline in the message (a
        file name, a key, a value as typed) is written as its escape."""
        click.echo(f"pads: error: {printable(self.format_message(), newlines=False)}", err=True)
