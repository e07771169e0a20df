"""``pads query``, ``pads compare`` and ``pads plot`` over a database holding every kind."""

import json

import pytest

from .conftest import ROOT


@pytest.fixture(scope="module")
def filled(tmp_path_factory):
    """A database with budget, availability, servo and simulation runs."""
    from .conftest import Pads

    pads = Pads(tmp_path_factory.mktemp("db") / "db")
    pads("budget")
    pads("budget", "--set", "update_interval=10 min")
    pads("availability", "--catalog", "table-3-5", "--duration", "2 hr")
    pads("servo-design", "--analysis", "tables")
    pads("simulate", "--runs", "3", "--duration", "30 min")
    pads(
        "simulate", "--runs", "3", "--duration", "30 min", "--set", "tracker.sensor_noise=5 arcsec"
    )
    return pads


def ids(pads, kind):
    return [r["run_id"] for r in pads.json("runs", "list", "--kind", kind)["runs"]]


def test_query_runs_and_tables(filled):
    doc = filled.json("query", "SELECT kind, count(*) AS n FROM runs GROUP BY kind ORDER BY kind")
    assert doc["columns"] == ["kind", "n"]
    assert dict(doc["rows"]) == {"availability": 1, "budget": 2, "servo": 1, "simulation": 2}
    doc = filled.json("query", "SELECT round(max(total_sigma_arcsec), 2) FROM runs")
    assert doc["rows"] == [[3.08]]  # the baseline at 10 min
    doc = filled.json("query", "SELECT count(DISTINCT run_id), count(*) FROM simulation_updates")
    assert doc["rows"] == [[2, 2 * 3 * 6]]
    doc = filled.json("query", "SELECT count(*) FROM budget_tree WHERE node_id = 'total'")
    assert doc["rows"] == [[2]]
    tables = filled.json("query", "--tables")["tables"]
    assert {
        "runs",
        "budget_tree",
        "simulation_updates",
        "simulation_runs",
        "availability_histogram",
        "servo_tables",
    } <= set(tables)


@pytest.mark.parametrize(
    "sql, fragment",
    [
        ("DELETE FROM runs", "read-only"),
        ("COPY (SELECT 1) TO 'x.csv'", "read-only"),
        ("CREATE TABLE t AS SELECT 1", "read-only"),
        ("SELECT * FROM nowhere", "nowhere"),
        ("SELEC 1", "syntax"),
    ],
)
def test_query_refuses_writes_and_reports_errors(filled, sql, fragment):
    result = filled("query", sql)
    assert result.exit_code == 2 and fragment in result.stderr.lower()
    assert len(result.stderr.strip().splitlines()) == 1


def test_compare_simulations(filled, tmp_path):
    a, b = ids(filled, "simulation")
    plot = tmp_path / "overlay.png"
    doc = filled.json("compare", a, b, "--plot", str(plot))
    assert doc["study_differences"] == [
        {"key": "tracker.sensor_noise", "values": ["5 arcsec", "1.3 arcsec"]}
    ]
    keys = {r["key"] for r in doc["metrics"]}
    assert "steady_state_rss_arcsec" in keys
    assert plot.read_bytes()[:4] == b"\x89PNG"
    text = filled("compare", a, b, "--no-plot").stdout
    assert "Study differences" in text and "tracker.sensor_noise" in text


def test_compare_budgets_and_identical_runs(filled, tmp_path):
    a, b = ids(filled, "budget")
    doc = filled.json("compare", a, b, "--plot", str(tmp_path / "b.png"))
    first = doc["metrics"][0]
    assert first["key"] == "total_sigma_arcsec"
    # Table 3-1's 3.160 at 10 min and 2.3225 at 5 min, with the modelled Computation row and
    # the SSU A/D
    assert first["values"][0] == pytest.approx(3.0785, abs=1e-3)
    assert first["rel"][0] == pytest.approx(2.2100 / 3.0785 - 1, abs=1e-3)
    same = filled("compare", a, a, "--no-plot").stdout
    assert "identical" in same and "same" in same


def test_compare_keeps_different_arrays_and_colliding_ids_apart():
    from pads_models.db.compare import brief, compare_documents
    from pads_models.results import flatten

    a = {
        "curve": [1.0, 2.0, 3.0, 4.0, 5.0],
        "tree": [{"id": "x", "v": 1}],
        "other": [{"id": "x", "v": 2}],
    }
    b = {**a, "curve": [1.0, 2.0, 3.5, 3.5, 5.0]}  # same length, mean and ends
    assert flatten(a)["x.v"] == 1 and flatten(a)["other.x.v"] == 2
    assert flatten(a)["curve"] == [1.0, 2.0, 3.0, 4.0, 5.0]
    rows = compare_documents([a, b], False)
    assert [r["key"] for r in rows] == ["curve"]
    assert rows[0]["diff"] == [[0.0, 0.0, 0.5, -0.5, 0.0]]
    assert brief(a["curve"]) == "[5 values: min 1, mean 3, max 5]"  # numbers, no hash


def test_compare_needs_two_runs(filled):
    result = filled("compare", ids(filled, "budget")[0])
    assert result.exit_code == 2 and "at least two runs" in result.stderr


def test_plot_regenerates_the_figures(filled, tmp_path):
    [run_id] = ids(filled, "servo")
    out = tmp_path / "figs"
    result = filled("plot", run_id, "--out", str(out))
    assert result.exit_code == 0, result.stderr
    assert (out / "figure_3_9.png").read_bytes()[:4] == b"\x89PNG"
    assert "results identical to the stored run" in result.stderr
    [sim] = ids(filled, "simulation")[:1]
    result = filled("plot", sim, "--out", str(tmp_path / "sim"))
    assert (tmp_path / "sim" / "figure_3_2.png").exists()
    assert "results identical" in result.stderr


def test_recorded_options_are_reused(filled, tmp_path):
    [run_id] = ids(filled, "servo")
    manifest = json.loads((filled.db / "runs" / run_id / "manifest.json").read_text())
    assert manifest["options"] == {"analyses": ["tables"], "gimbal": "both"}


def test_every_kind_is_in_the_database(filled):
    kinds = {r["kind"] for r in filled.json("runs", "list")["runs"]}
    assert kinds == {"budget", "availability", "servo", "simulation"}
    assert (ROOT / "studies").is_dir()


def test_query_over_kinds_whose_summaries_disagree_on_a_type(pads, tmp_path):
    """A summary key one kind writes as a boolean and another as a number (or a hostile
    manifest's 80-digit integer) becomes a text column of the runs view: the query works."""
    import json as _json

    pads("budget")
    pads("budget", "--set", "update_interval=10 min")
    first, second = pads.runs()
    for folder, value in ((first, True), (second, 10**80)):
        manifest = _json.loads((folder / "manifest.json").read_text())
        manifest["summary"]["mixed"] = value
        (folder / "manifest.json").write_text(_json.dumps(manifest))
    result = pads("query", "SELECT count(*) AS n, count(mixed) AS m FROM runs", "--format", "json")
    assert result.exit_code == 0, result.stderr
    assert _json.loads(result.stdout)["rows"] == [[2, 2]]
