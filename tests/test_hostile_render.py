"""What pads shows, with hostile text in a study (issue 18): a title or element name holding
invalid mathtext draws literally in every figure (``pads plot``, ``pads report``, the
library's figures); terminal escape sequences in one are printed escaped on stdout in every
text form (table, Markdown, CSV; JSON escapes them itself) and by runs list/show, compare
and regress; the ``--help`` examples keep their line continuations."""

from __future__ import annotations

import json
import re

import pytest

from .conftest import ROOT, run_process

MATH = r"$\undefinedmacro$"
# OSC 0 (set the window title) ended by BEL, a colour (CSI), the 8-bit CSI and a bidi
# override: what a terminal would act on or hide
ESCAPES = "\x1b]0;pwned\x07 \x1b[31mred \x9b2J \u202eevil"
SHOWN = r"\x1b]0;pwned\x07 \x1b[31mred \x9b2J \u202eevil"
RAW = re.compile(r"[\x00-\x09\x0b-\x1f\x7f-\x9f\u202a-\u202e\u2066-\u2069]")


@pytest.fixture(scope="module")
def hostile(tmp_path_factory):
    """A database with a budget whose title holds invalid mathtext and whose first element
    name holds it and escape sequences (a title must be printable: the loader refuses
    escapes there), and a plain budget: (Pads, hostile run id, plain run id)."""
    from .conftest import Pads

    pads = Pads(tmp_path_factory.mktemp("hostile") / "db")
    assert pads("budget").exit_code == 0
    result = pads("budget", "--set", f"title=T {MATH}", "--set", f"sta.name=Star {MATH} {ESCAPES}")
    assert result.exit_code == 0, result.output
    plain, bad = sorted(
        (p.name for p in pads.runs()),  # the same second: by overrides
        key=lambda r: bool(
            json.loads((pads.db / "runs" / r / "manifest.json").read_text())["overrides"]
        ),
    )
    return pads, bad, plain


def _shown_escaped(text: str) -> None:
    assert not RAW.search(text), repr(RAW.search(text))
    assert SHOWN in text


# --------------------------------------------------------------------------- printable


def test_printable_escapes_what_a_terminal_acts_on():
    from pads_models.render.tables import printable

    assert printable(ESCAPES) == SHOWN
    assert printable("plain é σ ± $x$ back\\slash") == "plain é σ ± $x$ back\\slash"
    assert printable("two\nlines\ttab\r") == "two\nlines\\ttab\\r"
    assert printable("two\nlines", newlines=False) == "two\\nlines"
    assert printable(printable(ESCAPES)) == SHOWN  # idempotent


def test_tables_escape_their_cells_and_keep_their_columns():
    from pads_models.render.tables import csv_text, markdown_table, text_table

    rows = [["Star\x1b[2J", "1.0"], ["Gyro", "2.0"]]
    lines = text_table(["name", "sigma"], rows, "lr").splitlines()
    assert lines[1].startswith("Star\\x1b[2J ")
    assert lines[1].index("1.0") == lines[2].index("2.0")  # the columns kept
    assert "| Star\\x1b[2J | 1.0 |" in markdown_table(["name", "sigma"], rows, "lr")
    assert csv_text(["name", "sigma"], rows).splitlines()[1] == "Star\\x1b[2J,1.0"


# --------------------------------------------------------------------------- stdout


@pytest.mark.parametrize("fmt", ["table", "markdown", "csv"])
def test_study_output_escaped_in_every_text_form(fmt):
    """A real process, stdout a pipe: click strips CSI colours there, not OSC, BEL or C1."""
    proc = run_process(
        "budget",
        "--no-save",
        "--format",
        fmt,
        "--set",
        f"sta.name=Star {ESCAPES}",
    )
    assert proc.returncode == 0, proc.stderr
    _shown_escaped(proc.stdout)
    assert f"Star {SHOWN}" in proc.stdout


def test_json_escapes_them_and_keeps_the_text(hostile):
    pads, _, _ = hostile
    result = pads("budget", "--no-save", "--format", "json", "--set", f"sta.name={ESCAPES}")
    assert result.exit_code == 0 and not RAW.search(result.stdout)
    assert "\\u001b]0;pwned\\u0007" in result.stdout
    assert json.loads(result.stdout)["elements"][0]["name"] == ESCAPES


def test_runs_list_show_and_compare_escaped(hostile):
    pads, bad, plain = hostile
    for args in (["runs", "list"], ["runs", "show", bad], ["compare", plain, bad, "--no-plot"]):
        result = pads(*args)
        assert result.exit_code == 0, result.output
        _shown_escaped(result.stdout)


def test_regress_lines_escaped(tmp_path):
    study = tmp_path / "hostile.yaml"
    study.write_text(
        f"schema: pads-budget/1\nbase: {ROOT / 'studies/budget/pads_baseline.yaml'}\n"
        "expectations:\n  metrics:\n"
        "    - {path: requirement_arcsec, value: 3.6, tolerance: 1.0e-9, "
        'source: "a \\e]0;pwned\\a source"}\n'
    )
    proc = run_process("regress", str(study))
    assert proc.returncode == 0, proc.stderr
    assert not RAW.search(proc.stdout) and "a \\x1b]0;pwned\\x07 source" in proc.stdout


# --------------------------------------------------------------------------- figures


def test_plot_draws_invalid_mathtext_literally(hostile, tmp_path):
    pads, bad, _ = hostile
    result = pads("plot", bad, "--out", str(tmp_path / "png"))
    assert result.exit_code == 0, result.output
    assert "Traceback" not in result.output
    assert (tmp_path / "png" / "budget_tree.png").read_bytes()[:4] == b"\x89PNG"
    result = pads("plot", bad, "--format", "svg", "--out", str(tmp_path / "svg"))
    assert result.exit_code == 0, result.output
    text = (tmp_path / "svg" / "budget_tree.svg").read_text()
    assert not RAW.search(text.replace("\n", ""))


def test_report_of_the_hostile_run(hostile, tmp_path):
    pads, bad, plain = hostile
    page = tmp_path / "r.html"
    result = pads("report", plain, bad, "-o", str(page))
    assert result.exit_code == 0, result.output
    text = page.read_text()
    assert not RAW.search(text.replace("\n", ""))
    assert "T $\\undefinedmacro$" in text  # title, as text
    assert "Star $\\undefinedmacro$ \\x1b]0;pwned\\x07" in text  # in the SVG too


def test_literal_texts_leaves_the_numbers_of_a_log_scale():
    """Titles, legends and tick labels given as text lose mathtext; the powers of ten of a
    log axis keep it; the figure draws."""
    from pads_models.render.tables import literal_texts, pyplot

    plt = pyplot()
    fig, (ax, bars) = plt.subplots(1, 2)
    ax.plot([1, 10, 100], label=MATH)
    ax.set_yscale("log")
    ax.set_title(MATH)
    ax.legend()
    bars.barh([0, 1], [1, 2])
    bars.set_yticks([0, 1], [MATH, "\x1b[31mred"])
    fig.suptitle(f"sup {MATH}")
    literal_texts(fig)
    fig.tight_layout()
    fig.canvas.draw()
    assert not ax.title.get_parse_math() and not fig.texts[0].get_parse_math()  # suptitle
    assert all(not t.get_parse_math() for t in ax.get_legend().get_texts())
    labels = bars.get_yticklabels()
    assert [t.get_text() for t in labels] == [MATH, "\\x1b[31mred"]
    assert all(not t.get_parse_math() for t in labels)
    powers = [t for t in ax.get_yticklabels() if t.get_text()]
    assert powers and all(t.get_parse_math() and "mathdefault" in t.get_text() for t in powers)
    plt.close(fig)


def test_every_figure_of_a_hostile_result_draws():
    """The library's figures (as a notebook draws them) with a hostile title."""
    import matplotlib.pyplot as plt

    import pads_models as pads

    study = pads.override(
        pads.load_study(ROOT / "studies/budget/pads_baseline.yaml"),
        [f"title={MATH}", f"sta.name={MATH} {ESCAPES}"],
    )
    for name, fig in pads.run(study).figures().items():
        fig.canvas.draw()  # raised before
        title = fig.axes[0].get_title()
        assert title.startswith(MATH), (name, title)
        plt.close(fig)


# --------------------------------------------------------------------------- --help


def test_help_examples_keep_their_line_continuations():
    """An example broken over two lines in a command's source shows its '\\' in --help (a
    single backslash in the Python string joined the lines instead)."""
    from click.testing import CliRunner

    from pads_cli.main import cli, commands

    for name in commands():
        text = CliRunner().invoke(cli, [name, "--help"]).output
        examples = text.split("Examples:", 1)[-1].splitlines()
        for line in examples:
            assert not re.search(r"\S {4,}--", line), (name, line)  # lines joined
