"""``pads report``: the HTML page of stored runs (pads_models/report.py), its bad
input, escaping of what comes from a run, ``pads plot --format``, and the page loaded in a
real browser (headless Chromium, skipped with the reason when none is installed)."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess

import pytest

ATTACK = (
    '<script>document.body.dataset.pwned="1"</script>'
    '<img src=x onerror="document.body.dataset.pwned=2"> $x & "q"'
)
SMALL_SIMULATION = ("--set", "run.runs=3", "--set", "run.duration=20 min")


@pytest.fixture(scope="module")
def db(tmp_path_factory):
    """A database of two budgets (one with an attacker's title), a flight-software sizing,
    two small simulations and an availability run (whose PNG is saved with it): {kind: [run
    ids]}, the folder."""
    from tests.conftest import Pads

    folder = tmp_path_factory.mktemp("report")
    pads = Pads(folder / "db")
    for args in (
        ["budget"],
        ["budget", "--set", f"title={ATTACK}"],
        ["flight-software"],
        ["simulate", *SMALL_SIMULATION],
        ["simulate", *SMALL_SIMULATION, "--seed", "2"],
        ["availability"],
    ):
        assert pads(*args).exit_code == 0
    by_kind: dict[str, list[str]] = {}
    for run in sorted(p.name for p in pads.runs()):
        by_kind.setdefault(run.split("-", 1)[1].rsplit("-", 1)[0], []).append(run)
    return pads, by_kind, folder


def _report(pads, *args):
    return pads("report", *args)


def test_report_of_every_kind_held(db, tmp_path):
    pads, runs, _ = db
    ids = runs["budget"] + runs["flight-software"] + runs["simulation"]
    out = tmp_path / "report.html"
    result = _report(pads, *ids, "-o", str(out))
    assert result.exit_code == 0, result.output
    assert result.stdout.strip() == str(out)
    page = out.read_text()
    for run_id in ids:
        assert run_id in page
    assert page.count('<section id="run-') == len(ids)
    # the budget's tree and requirement, the sizing table, per-update statistics
    assert "<h4>tree</h4>" in page and "total 1-sigma per axis" in page
    assert "<summary>runs: statistics of its" not in page  # 3 runs: listed whole
    assert "<h4>sizing</h4>" in page
    assert "updates: per-update statistics" in page and "error_rss_p90_arcsec" in page
    # runs of one kind compared and overlaid; the kind alone (flight software) is not
    assert 'id="compare-budget"' in page and 'id="compare-simulation"' in page
    assert 'id="compare-flight-software"' not in page
    assert "Study differences" in page
    # self-contained: figures inline, nothing fetched, no script at all
    assert page.count("<svg") >= len(ids) + 2
    assert not re.search(r"""(src|href)=["']?(https?:)?//""", page)
    assert "<script" not in page.lower()
    assert "Content-Security-Policy" in page


def test_attacker_title_is_escaped(db, tmp_path):
    pads, runs, _ = db
    out = tmp_path / "attack.html"
    attacker = next(
        r
        for r in runs["budget"]
        if "title=" in (pads.db / "runs" / r / "manifest.json").read_text()
    )
    assert _report(pads, attacker, "-o", str(out)).exit_code == 0
    page = out.read_text()
    assert "&lt;script&gt;document.body.dataset.pwned" in page
    tags = _tags(page)
    assert "script" not in {t for t, _ in tags}
    assert not [a for _, attrs in tags for a, _ in attrs if a.startswith("on")]
    assert all(
        v.startswith("data:image/png;base64,")
        for t, attrs in tags
        if t == "img"
        for a, v in attrs
        if a == "src"
    )


def test_page_structure_for_other_tools(db, tmp_path):
    """What validators (vnu, html-validate) and accessibility checkers (axe) ask of the page,
    checked with html.parser: one <main> holding the sections, every table with <thead> or
    <tbody> rows, every scroll box a focusable region with a label of its own, every figure
    described (inline SVG role=img with a label, PNGs with more than their file name), no
    matplotlib metadata block, no id twice, no raw control character."""
    pads, runs, _ = db
    ids = runs["budget"] + runs["flight-software"] + runs["simulation"] + runs["availability"]
    out = tmp_path / "report.html"
    assert _report(pads, *ids, "-o", str(out)).exit_code == 0
    page = out.read_text()
    tags = [(t, dict(a)) for t, a in _tags(page)]
    names = [t for t, _ in tags]
    assert names.count("main") == 1
    assert names.index("main") < names.index("section")
    assert page.endswith("</main></body></html>\n")
    assert names.count("tbody") == names.count("table") > 10
    boxes = [a for t, a in tags if "scroll" in a.get("class", "")]
    assert boxes and all(a.get("tabindex") == "0" and a.get("aria-label") for a in boxes)
    assert len({a["aria-label"] for a in boxes}) == len(boxes)
    svgs = [a for t, a in tags if t == "svg"]
    assert len(svgs) > len(ids)
    assert all(a.get("role") == "img" and a["aria-label"].startswith("Figure. ") for a in svgs)
    assert any("for Star Tracker; " in a["aria-label"] for a in svgs)  # the budget tree
    alts = [a["alt"] for t, a in tags if t == "img"]
    assert alts and all(len(alt) > 40 and not alt.endswith(".png") for alt in alts)
    assert "<metadata" not in page and "rdf:RDF" not in page
    all_ids = [a["id"] for _, a in tags if "id" in a]
    assert len(all_ids) == len(set(all_ids)) > 100
    for ref in re.findall(r'(?:url\(#|href="#)([^")]+)', page):  # references resolve
        assert ref in all_ids, ref
    assert not re.search(r"[\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x9f]", page)
    validator = shutil.which("html-validate")  # only where it is installed
    if validator:
        proc = subprocess.run([validator, str(out)], capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, proc.stdout[-3000:]


def _tags(page: str) -> list[tuple[str, list]]:
    """Every element of a page: (tag, [(attribute, value)])."""
    from html.parser import HTMLParser

    found = []

    class Parser(HTMLParser):
        def handle_starttag(self, tag, attrs):
            found.append((tag, attrs))

    Parser().feed(page)
    return found


@pytest.mark.parametrize(
    "case", ["unknown run", "missing folder", "exists", "no output", "is a folder", "named twice"]
)
def test_bad_input(db, tmp_path, case):
    pads, runs, _ = db
    run = runs["budget"][0]
    target = tmp_path / "r.html"
    args = {
        "unknown run": ["20991231T0000", "-o", str(target)],
        "missing folder": [run, "-o", str(tmp_path / "nowhere" / "r.html")],
        "exists": [run, "-o", str(target)],
        "no output": [run],
        "is a folder": [run, "-o", str(tmp_path)],
        "named twice": [run, run[:20], "-o", str(target)],
    }[case]
    if case == "exists":
        target.write_text("keep me")
    before = sorted(p.name for p in tmp_path.iterdir())
    result = _report(pads, *args)
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    if case == "no output":  # click's usage error
        assert "Missing option '-o' / '--output'" in result.stderr
    else:
        assert len(result.stderr.strip().splitlines()) == 1, result.stderr
        assert result.stderr.startswith("pads: error: ")
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    if case == "exists":
        assert target.read_text() == "keep me"
        assert "--force" in result.stderr
        assert _report(pads, *args, "--force").exit_code == 0
        assert target.read_text().startswith("<!DOCTYPE html>")


def test_plot_formats(db, tmp_path):
    pads, runs, _ = db
    for fmt, magic in (("svg", b"<?xml"), ("pdf", b"%PDF")):
        out = tmp_path / fmt
        result = pads("plot", runs["budget"][0], "--format", fmt, "--out", str(out))
        assert result.exit_code == 0, result.output
        files = sorted(out.iterdir())
        assert files and all(
            f.suffix == f".{fmt}" and f.read_bytes().startswith(magic) for f in files
        )
        assert result.stdout.split() == [str(f) for f in files]


# --------------------------------------------------------------------------- a browser

PROBE = """<script>
window.__errors = [];
window.addEventListener('error', e => window.__errors.push(String(e.message)));
const _err = console.error;
console.error = (...a) => { window.__errors.push(a.join(' ')); _err(...a); };
window.addEventListener('load', () => {
  const figs = [...document.querySelectorAll('figure svg, figure img')].map(e => {
    const r = e.getBoundingClientRect();
    return {tag: e.tagName.toLowerCase(), w: r.width, h: r.height,
            complete: e.tagName.toLowerCase() !== 'img' || e.naturalWidth > 0};
  });
  const pre = document.createElement('pre');
  pre.id = 'probe';
  pre.textContent = JSON.stringify({figures: figs, errors: window.__errors,
                                    pwned: document.body.dataset.pwned || null,
                                    scripts: document.scripts.length});
  document.body.appendChild(pre);
});
</script>"""


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        found = shutil.which(name)
        if found:
            return found
    return None


def _browser(chromium: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [
            chromium,
            "--headless=new",
            "--disable-gpu",
            "--no-sandbox",
            "--no-first-run",
            "--disable-extensions",
            "--mute-audio",
            "--enable-logging=stderr",
            "--v=0",
            *args,
        ],
        capture_output=True,
        text=True,
        timeout=180,
        env={**os.environ, "LANG": "C.UTF-8"},
    )


def _console(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if ":CONSOLE" in line]


def test_page_in_a_browser(db, tmp_path):
    """The page as a browser shows it: no console message (an error, or a script or a
    resource the page's CSP refused), every figure drawn with a size, the attacker's title
    inert, and a screenshot that is not blank."""
    chromium = _chromium()
    if chromium is None:
        print("SKIPPED: no chromium on PATH (.ci/run installs it with apt-get when it can)")
        pytest.skip("no chromium, chromium-browser or google-chrome on PATH")
    pads, runs, _ = db
    ids = runs["budget"] + runs["flight-software"] + runs["simulation"]
    page = tmp_path / "report.html"
    assert _report(pads, *ids, "-o", str(page)).exit_code == 0
    text = page.read_text()
    n_figures = text.count("<figure>")

    # 1. the page itself, with its strict CSP: nothing logged to the console, and a
    # screenshot with something on it
    shot = tmp_path / "report.png"
    proc = _browser(
        chromium,
        f"--screenshot={shot}",
        "--window-size=1200,3000",
        "--hide-scrollbars",
        page.as_uri(),
    )
    assert shot.exists(), proc.stderr[-2000:]
    assert _console(proc.stderr) == []
    from PIL import Image

    image = Image.open(shot).convert("RGB")
    assert image.size == (1200, 3000)
    colours = image.getcolors(maxcolors=1 << 20)
    assert colours is None or len(colours) > 50  # text, tables and a figure
    if os.environ.get("PADS_REPORT_SHOT"):  # to look at it
        shutil.copy(shot, os.environ["PADS_REPORT_SHOT"])

    # 2. a copy whose CSP lets a probe script run (an injected title would run too):
    # every figure has a size, no error, the attacker's markup did nothing
    probe = text.replace(
        f'content="{_csp()}"',
        "content=\"default-src 'none'; "
        "style-src 'unsafe-inline'; img-src data:; script-src "
        "'unsafe-inline'\"",
    ).replace("</head>", PROBE + "</head>", 1)
    copy = tmp_path / "probe.html"
    copy.write_text(probe)
    proc = _browser(
        chromium,
        "--window-size=1200,3000",
        "--virtual-time-budget=10000",
        "--dump-dom",
        copy.as_uri(),
    )
    found = re.search(r'<pre id="probe">(.*?)</pre>', proc.stdout, re.S)
    assert found, proc.stderr[-2000:]
    from html import unescape

    probe_doc = json.loads(unescape(found.group(1)))
    assert probe_doc["errors"] == []
    assert probe_doc["pwned"] is None and probe_doc["scripts"] == 1
    assert len(probe_doc["figures"]) == n_figures > len(ids)
    for f in probe_doc["figures"]:
        assert f["w"] > 100 and f["h"] > 50 and f["complete"], f
    assert _console(proc.stderr) == []


def _csp() -> str:
    from pads_models.report import CSP

    return CSP


def test_monte_carlo_tables_summarised():
    """A Monte Carlo updates table becomes per-update statistics (NaN left out); a long
    runs table the statistics of its columns."""
    import numpy as np
    import pyarrow as pa

    from pads_models.report import _per_column, _per_update

    err = np.array([1.0, 3.0, np.nan, 10.0, 20.0, 30.0])
    stats = _per_update(
        {
            "run": np.array([0, 1, 2, 0, 1, 2]),
            "update": np.array([0, 0, 0, 1, 1, 1]),
            "error_rss_arcsec": err,
            "star_id": pa.chunked_array([["a"] * 6]),
        }
    )
    assert stats["update"] == [0, 1] and stats["runs"] == [3, 3]
    assert stats["error_rss_arcsec"] == [2.0, 20.0]
    assert stats["error_rss_p90_arcsec"] == pytest.approx([2.8, 28.0])
    assert "star_id" not in stats and "run" not in stats
    cols = _per_column(
        {
            "run": np.arange(4),
            "x": np.array([1.0, 2.0, np.nan, 5.0]),
            "status": pa.chunked_array([["ok", "ok", "failed", None]]),
        }
    )
    assert cols["column"] == ["x", "status"] and cols["count"] == [3, 3]
    assert cols["mean"][0] == pytest.approx(8 / 3) and cols["max"][0] == 5.0
    assert cols["values"][1] == "ok (2), failed (1)"


def test_figures_recomputed_where_cheap_or_asked(db, tmp_path):
    """A budget's figures are drawn again (its run keeps none); a simulation's come from its
    stored tables (its run keeps no PNG), or, with --recompute, from its result computed
    again."""
    pads, runs, _ = db
    out = tmp_path / "r.html"
    assert _report(pads, runs["budget"][0], runs["simulation"][0], "-o", str(out)).exit_code == 0
    page = out.read_text()
    assert "<figcaption>budget_tree (computed again from the recorded study)" in page
    assert "<figcaption>drawn from the run&#x27;s stored tables" in page
    assert "saved with the run" not in page  # a simulation keeps no PNG
    assert "differ from the stored run" not in page
    result = _report(pads, runs["simulation"][0], "-o", str(out), "--recompute", "--force")
    assert result.exit_code == 0, result.output
    page = out.read_text()
    assert "<figcaption>figure_3_2 (computed again from the recorded study)" in page
    assert "saved with the run" not in page and "differ from the stored run" not in page
    assert "figures recomputed from the recorded studies" in page


def test_a_budget_that_no_longer_computes_falls_back_to_its_tables(db, tmp_path, monkeypatch):
    from pads_models.database import StoredRun
    from pads_models.errors import PadsError

    def fails(self):
        raise PadsError("study.json: no longer valid")

    monkeypatch.setattr(StoredRun, "recompute", fails)
    pads, runs, _ = db
    out = tmp_path / "r.html"
    assert _report(pads, runs["budget"][0], "-o", str(out)).exit_code == 0
    page = out.read_text()
    assert "not computed again (study.json: no longer valid)" in page
    assert "<figcaption>drawn from the run&#x27;s stored tables" in page
    result = _report(pads, runs["budget"][0], "-o", str(out), "--force", "--recompute")
    assert result.exit_code == 2 and "no longer valid" in result.stderr


def test_covariance_contributions_shown_as_a_table():
    from pads_models.report import _result_tables

    html = _result_tables(
        {
            "contributions": [
                {
                    "source": "<b>sensor_noise</b>",
                    "budget_id": "ssu_nea",
                    "steady_state_rss_arcsec": 2.387,
                    "share_of_variance": 0.465,
                },
                {
                    "source": "gyro_bias",
                    "budget_id": None,
                    "steady_state_rss_arcsec": 1.0,
                    "share_of_variance": 0.1,
                },
            ]
        }
    )
    assert html[0].startswith("<h4>contributions (steady state)</h4>")
    assert "&lt;b&gt;sensor_noise" in html[0] and "<b>" not in html[0]
    assert html[0].count("<tr>") == 3 and ">2.387<" in html[0]
    assert _result_tables({"total": 1}) == []
