"""Aligned text, Markdown and CSV tables; text made safe to print (``printable``) and to
draw in a figure (``literal_texts``)."""

from __future__ import annotations

import csv
import io


def printable(text: str, newlines: bool = True) -> str:
    """``text`` with every character a terminal would act on or not show written as its
    Python escape: the control characters (ESC, BEL, CR, tab, the C1 controls such as CSI
    U+009B: no escape sequence such as OSC 0 or a colour gets through), the format
    characters (bidi overrides, zero-width) and the separators other than the space
    (``\\x1b``, ``\\u202e``); newlines pass unless ``newlines`` is False."""
    if (text.replace("\n", "") if newlines else text).isprintable():  # the common case
        return text
    return "".join(
        c if c.isprintable() or (newlines and c == "\n") else repr(c)[1:-1] for c in text
    )


def _cell(value: str) -> str:
    return printable(value, newlines=False)


def text_table(headers: list[str], rows: list[list[str]], align: str) -> str:
    """Columns padded to width; ``align`` has one 'l' or 'r' per column.  Cells are made
    ``printable`` (a newline too), so a hostile name neither reaches the terminal raw nor
    breaks the columns."""
    headers, rows = [_cell(h) for h in headers], [[_cell(c) for c in r] for r in rows]
    widths = [max([len(h)] + [len(r[i]) for r in rows]) for i, h in enumerate(headers)]

    def line(cells):
        out = [
            c.ljust(w) if a == "l" else c.rjust(w)
            for c, w, a in zip(cells, widths, align, strict=True)
        ]
        return "  ".join(out).rstrip()

    return "\n".join([line(headers)] + [line(r) for r in rows])


def markdown_table(headers: list[str], rows: list[list[str]], align: str) -> str:
    """A Markdown table; leading spaces of a cell (tree indentation) are kept as
    non-breaking spaces, which Markdown renderers do not collapse."""
    rule = ["---:" if a == "r" else "---" for a in align]

    def cell(c: str) -> str:
        stripped = _cell(c).lstrip(" ")
        return "&nbsp;" * (len(c) - len(stripped)) + stripped.replace("|", "\\|")

    lines = [headers, rule] + rows
    return "\n".join("| " + " | ".join(cell(c) for c in r) + " |" for r in lines)


def csv_text(headers: list[str], rows: list[list]) -> str:
    """CSV; text cells ``printable`` (a newline stays, quoted)."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(headers)
    writer.writerows([printable(c) if isinstance(c, str) else c for c in r] for r in rows)
    return buf.getvalue().rstrip("\n")


def pyplot():
    """matplotlib's pyplot on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def literal_texts(fig):
    """Every text of the Figure ``fig`` drawn as written: titles, axis labels, legends and
    the tick labels given as text (study titles, budget element names, overrides) with
    mathtext and TeX off, so ``$\\alpha$`` in a name is drawn as those characters and a
    formula that does not parse cannot stop the figure; made ``printable`` too.  The tick
    labels of matplotlib's number formatters (a log scale's powers of ten are mathtext) are
    left as they are.  Every figure calls it once its texts are set, before its layout;
    returns ``fig``."""
    from matplotlib.text import Text
    from matplotlib.ticker import FuncFormatter, LogFormatter, ScalarFormatter

    numbers = set()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            numbers.add(axis.offsetText)
            for ticks, formatter, use in (
                (axis.get_major_ticks, axis.get_major_formatter(), axis.set_major_formatter),
                (axis.get_minor_ticks, axis.get_minor_formatter(), axis.set_minor_formatter),
            ):
                if isinstance(formatter, (ScalarFormatter, LogFormatter)):  # every tick now
                    numbers.update(t for tick in ticks() for t in (tick.label1, tick.label2))
                else:  # labels given as text
                    use(FuncFormatter(lambda x, pos, f=formatter: printable(f(x, pos))))
    for text in fig.findobj(Text):
        if text not in numbers:
            text.set_parse_math(False)
            text.set_usetex(False)
            text.set_text(printable(text.get_text()))
    return fig
