"""The built-in studies from an installed tool (issue 18, items 12, 13 and 16): ``pads studies
list / show / copy``, ``builtin:`` wherever a study file or a ``base:`` goes, a hint of the
built-in when a ``studies/...`` path is missing, paths shown relative to the working folder
and built-ins as ``builtin:NAME``, and a distribution name that is not someone else's."""

from __future__ import annotations

import json
import os
import re
import shutil
import tomllib

import pytest

import pads_models as pads
from pads_models.study import builtin

from .conftest import ROOT, Pads, one_line_error, tree_digest
from .test_completion import _complete


@pytest.fixture
def here(tmp_path, monkeypatch):
    """An empty working folder (no studies/ beside it) with a database in it."""
    folder = tmp_path / "work"
    folder.mkdir()
    monkeypatch.chdir(folder)
    cli = Pads(folder / "db")
    cli.folder = folder
    return cli


def studies(cli, *args):
    """``pads studies ...`` (it takes no --db)."""
    return cli("studies", *args, db=False)


def studies_json(cli, *args) -> dict:
    result = studies(cli, *args, "--format", "json")
    assert result.exit_code == 0, result.stderr
    return json.loads(result.stdout)


# --------------------------------------------------------------------------- pads studies


def test_list_names_every_built_in_with_its_kind_and_title(here):
    listed = studies_json(here, "list")["studies"]
    assert [s["name"] for s in listed] == builtin.builtin_names()
    by_name = {s["name"]: s for s in listed}
    assert by_name["budget/pads_baseline"] == {
        "name": "budget/pads_baseline",
        "builtin": "builtin:budget/pads_baseline",
        "kind": "budget",
        "title": "PADS error summary (inertial attitude determination)",
    }
    assert by_name["covariance/geo_baseline"]["kind"] == "covariance"
    assert (
        by_name["covariance/geo_baseline"]["title"] == "PADS baseline, geosynchronous (Table 3-6)"
    )  # its base's title
    table = studies(here, "list", "--kind", "servo")
    assert table.exit_code == 0
    assert table.stdout.splitlines()[1].split()[:2] == ["servo/pads_sta", "servo"]
    assert len(table.stdout.splitlines()) == 2
    assert not here.db.exists()


def test_list_shows_the_built_in_systems_after_the_studies(here):
    """The systems (kind system) follow the studies in the table, and are the JSON object's
    ``systems``; --kind system lists only them, any other kind none of them."""
    doc = studies_json(here, "list")
    assert [s["name"] for s in doc["systems"]] == builtin.builtin_system_names()
    assert doc["systems"][1] == {
        "name": "systems/pads_1977",
        "builtin": "builtin:systems/pads_1977",
        "kind": "system",
        "title": "PADS as simulated (Table 3-6)",
    }
    rows = [line.split()[:2] for line in studies(here, "list").stdout.splitlines()[1:]]
    names = builtin.builtin_names() + builtin.builtin_system_names()
    assert [name for name, _ in rows] == names
    assert [kind for _, kind in rows[-3:]] == ["system"] * 3
    only = studies_json(here, "list", "--kind", "system")
    assert only == {"studies": [], "systems": doc["systems"]}
    assert studies_json(here, "list", "--kind", "budget")["systems"] == []
    table = studies(here, "list", "--kind", "system").stdout.splitlines()
    assert [line.split()[1] for line in table[1:]] == ["system"] * 3
    assert not here.db.exists()


def test_a_copied_system_runs_from_an_empty_folder(here):
    """show prints a built-in system; its copy names its base builtin:NAME, so --system
    takes it from a folder with nothing else in it."""
    shown = studies_json(here, "show", "systems/pads_1977_specification")
    assert shown["kind"] == "system"
    result = studies(here, "copy", "systems/pads_1977_specification", "my.yaml")
    assert result.exit_code == 0, result.stderr
    assert result.stdout.strip() == "my.yaml"
    text = (here.folder / "my.yaml").read_text()
    assert text == shown["yaml"] and "base: builtin:systems/pads_1977\n" in text
    assert sorted(os.listdir(here.folder)) == ["my.yaml"]
    for name in ("systems/pads_1977", "systems/pads_1977_specification"):
        assert studies(here, "copy", name, "my.yaml", "--force").exit_code == 0
        result = here("budget", "--system", "my.yaml", "--no-save", "--format", "json")
        assert result.exit_code == 0, result.stderr
        assert json.loads(result.stdout)["total"]
    assert sorted(os.listdir(here.folder)) == ["my.yaml"]


def test_show_prints_the_yaml_a_copy_gets(here):
    shown = studies(here, "show", "simulate/table_3_7/update_10min")
    assert shown.exit_code == 0
    assert shown.stdout == builtin.builtin_text("simulate/table_3_7/update_10min")
    assert "base: builtin:simulate/geo_baseline\n" in shown.stdout
    assert "ratio_to: builtin:simulate/geo_baseline," in shown.stdout
    shipped = (ROOT / "studies/simulate/table_3_7/update_10min.yaml").read_text()
    assert len(shown.stdout.splitlines()) == len(shipped.splitlines())  # same line numbers
    doc = studies_json(here, "show", "builtin:budget/pads_photon_nea")
    assert doc["name"] == "budget/pads_photon_nea" and doc["kind"] == "budget"
    assert doc["yaml"].startswith("#") and "base: builtin:budget/pads_baseline" in doc["yaml"]
    assert studies(here, "show", "availability/iss_2008.tle").stdout.startswith("ISS (ZARYA)")


@pytest.mark.parametrize(
    "args, fragment",
    [
        (
            ["show", "budget/pads_basline"],
            "builtin:budget/pads_basline: no such built-in study "
            "(did you mean builtin:budget/pads_baseline?)",
        ),
        (["show", "nothing/like/it"], "no such built-in study (pads studies list shows them)"),
        (["show", "../pyproject.toml"], "no such file among the built-in studies"),
        (["show", "/etc/passwd"], "no such built-in study"),
        (["copy", "budget/pads_baseline", "no/folder/x.yaml"], "no such folder no/folder"),
    ],
)
def test_bad_names_and_targets_are_one_line(here, args, fragment):
    one_line_error(studies(here, *args), 2, fragment)
    assert sorted(os.listdir(here.folder)) == []


def test_a_copy_runs_from_a_folder_without_the_studies(here):
    """Its base is named builtin:NAME, so it runs where no studies/ folder is."""
    copied = studies(here, "copy", "budget/pads_photon_nea")
    assert copied.exit_code == 0 and copied.stdout.strip() == "pads_photon_nea.yaml"
    text = (here.folder / "pads_photon_nea.yaml").read_text()
    assert text == builtin.builtin_text("budget/pads_photon_nea")
    ran = here.json("budget", "pads_photon_nea.yaml", "--no-save")
    assert ran["total"]["sigma_arcsec"] == pytest.approx(
        pads.run("builtin:budget/pads_photon_nea").total.sigma_arcsec
    )
    (here.folder / "sub").mkdir()
    assert studies(
        here, "copy", "simulate/table_3_7/update_2min", "sub"
    ).stdout.strip() == os.path.join("sub", "update_2min.yaml")
    assert (
        pads.load_study("sub/update_2min.yaml").expectations.metrics[0].ratio_to
        == "builtin:simulate/geo_baseline"
    )


def test_a_copy_never_replaces_what_it_should_not(here, tmp_path):
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "precious.yaml").write_text("mine\n")
    (here.folder / "mine.yaml").write_text("my edits\n")
    os.symlink(outside / "precious.yaml", here.folder / "link.yaml")
    os.mkfifo(here.folder / "pipe.yaml")
    before = tree_digest(tmp_path)
    one_line_error(
        studies(here, "copy", "budget/pads_baseline", "mine.yaml"),
        2,
        "mine.yaml: exists (use --force to replace it)",
    )
    for target, what in (
        ("link.yaml", "a symbolic link"),
        ("pipe.yaml", "a FIFO"),
        ("/dev/null", "a character device"),
    ):
        one_line_error(
            studies(here, "copy", "budget/pads_baseline", target, "--force"),
            2,
            f"{target}: is {what}; pads replaces only regular files",
        )
    assert tree_digest(tmp_path) == before
    replaced = studies(here, "copy", "budget/pads_baseline", "mine.yaml", "--force")
    assert replaced.exit_code == 0
    assert (here.folder / "mine.yaml").read_text() == builtin.builtin_text("budget/pads_baseline")
    assert [p.name for p in here.folder.iterdir() if p.name.endswith(".tmp")] == []


def test_a_study_that_reads_a_file_beside_it_says_so(here):
    copied = studies(here, "copy", "availability/tle_iss")
    assert copied.exit_code == 0
    assert (
        copied.stderr.strip() == "pads: it reads iss_2008.tle beside it: pads studies copy "
        "availability/iss_2008.tle"
    )
    assert studies(here, "copy", "availability/iss_2008.tle").exit_code == 0
    ran = here.json("availability", "tle_iss.yaml", "--duration", "1 hr", "--no-save")
    assert ran["orbit"]["type"] == "tle" and ran["n_epochs"] > 0


def test_names_complete(tmp_path):
    items = _complete("studies show budget/pads_b", tmp_path, tmp_path / "db")
    assert items == [("plain", "budget/pads_baseline")]
    assert ("plain", "builtin:servo/pads_sta") in _complete(
        "studies copy builtin:serv", tmp_path, tmp_path / "db"
    )


# --------------------------------------------------------------------------- builtin: anywhere


def test_a_base_may_be_a_built_in(here):
    (here.folder / "mine.yaml").write_text(
        "schema: pads-simulation/1\n"
        "base: builtin:simulate/geo_baseline\n"
        "run: {runs: 2, duration: 20 min}\n"
    )
    study = pads.load_study("mine.yaml")
    assert study.model.run.runs == 2 and study.model.title.startswith("PADS baseline")
    (here.folder / "bad.yaml").write_text(
        "schema: pads-simulation/1\nrun: {runs: 2}\nbase: builtin:simulate/geo_basline\n"
    )
    one_line_error(
        here("simulate", "bad.yaml"),
        2,
        "bad.yaml:3: base: builtin:simulate/geo_basline: no such built-in study "
        "(did you mean builtin:simulate/geo_baseline?)",
    )
    (here.folder / "kind.yaml").write_text(
        "schema: pads-budget/1\nbase: builtin:simulate/geo_baseline\n"
    )
    one_line_error(
        here("budget", "kind.yaml"),
        2,
        "base 'builtin:simulate/geo_baseline' is a "
        "pads-simulation/1 study, this file is a pads-budget/1 study",
    )
    assert not here.db.exists()


def test_an_error_in_a_built_in_base_names_it_by_its_name(here):
    (here.folder / "mine.yaml").write_text(
        "schema: pads-budget/1\nbase: builtin:budget/pads_photon_nea\n"
    )
    one_line_error(
        here("budget", "mine.yaml", "--set", "update_interval=5 deg"),
        2,
        "builtin:budget/pads_baseline:113: elements[2].children[0].interval:",
    )


@pytest.mark.parametrize(
    "args, fragment",
    [
        (
            ["budget", "studies/budget/pads_photon_nea.yaml"],
            "studies/budget/pads_photon_nea.yaml: no such study file (the built-in of that name: "
            "builtin:budget/pads_photon_nea)",
        ),
        (
            ["regress", "studies/budget"],
            "studies/budget: no such file or folder (the built-in of that name: builtin:budget)",
        ),
        (
            ["availability", "--tle", "studies/availability/iss_2008.tle"],
            "studies/availability/iss_2008.tle: no such TLE file (the built-in file of that name: "
            "builtin:availability/iss_2008.tle)",
        ),
        (
            ["budget", "studies/budget/nothing.yaml"],
            "studies/budget/nothing.yaml: no such study file",
        ),
    ],
)
def test_a_missing_studies_path_names_the_built_in(here, args, fragment):
    """Before: 'no such study file' and no hint of the builtin: name."""
    err = one_line_error(here(*args), 2, fragment)
    assert err.endswith(fragment)
    assert not here.db.exists()


def test_regress_takes_built_in_names(here):
    result = here("regress", "builtin:budget/table_3_1", db=False)
    assert result.exit_code == 0, result.stdout
    lines = [ln for ln in result.stdout.splitlines() if ln.startswith("PASS")]
    assert lines and all(ln.startswith("PASS  builtin:budget/table_3_1  ") for ln in lines)
    ratio = (
        "schema: pads-budget/1\nbase: builtin:budget/table_3_1\nexpectations:\n  "
        "metrics:\n    - {path: total.sigma_arcsec, ratio_to: builtin:budget/table_3_%s, "
        "value: 1.0, tolerance: 1.0e-9}\n"
    )
    (here.folder / "ratio.yaml").write_text(ratio % "1")
    assert "1 passed, 0 failed" in here("regress", "ratio.yaml", db=False).stdout
    (here.folder / "ratio.yaml").write_text(ratio % "x")
    one_line_error(
        here("regress", "ratio.yaml", db=False),
        2,
        "ratio.yaml: expectations.metrics: ratio_to: builtin:budget/table_3_x: no such "
        "built-in study (did you mean builtin:budget/table_3_1?)",
    )


# --------------------------------------------------------------------------- paths shown


@pytest.fixture
def installed(tmp_path, monkeypatch):
    """The built-in studies as an installed pads has them: in a package's data folder (here
    inside the working folder, as a project's .venv is), not a checkout's studies/."""
    site = tmp_path / "project" / ".venv" / "lib" / "site-packages" / "pads_models" / "_data"
    shutil.copytree(ROOT / "studies", site / "studies")
    monkeypatch.setattr(builtin, "STUDIES", site / "studies")
    monkeypatch.setattr("pads_models.data.STUDIES", site / "studies")  # shown's
    monkeypatch.setattr("pads_models.data.PACKAGED", True)
    monkeypatch.setattr("pads_models.regression.STUDIES", site / "studies")
    monkeypatch.chdir(tmp_path / "project")
    return site / "studies"


def test_an_installed_built_in_is_shown_by_its_name(installed):
    path = installed / "simulate" / "table_3_7" / "update_2min.yaml"
    assert builtin.shown(path) == "builtin:simulate/table_3_7/update_2min"
    assert (
        builtin.shown(installed / "availability" / "iss_2008.tle")
        == "builtin:availability/iss_2008.tle"
    )
    assert builtin.shown(os.path.join("somewhere", "mine.yaml")) == "somewhere/mine.yaml"
    assert builtin.shown(os.path.abspath("mine.yaml")) == "mine.yaml"
    assert builtin.shown("/elsewhere/mine.yaml") == "/elsewhere/mine.yaml"
    assert (
        builtin.shown_in(f"orbit={{type: tle, file: '{os.path.abspath('x.tle')}'}}")
        == "orbit={type: tle, file: 'x.tle'}"
    )
    study = pads.load_study("builtin:covariance/geo_baseline")
    assert study.file == "builtin:covariance/geo_baseline" and study.name == "geo_baseline"
    assert study.folder == (installed / "covariance").resolve()
    assert study.location == "builtin:covariance/geo_baseline"
    assert study.lines[("run",)][0] == "builtin:simulate/geo_baseline"  # its base, by name


def test_regress_report_and_runs_list_show_no_installation_path(installed, tmp_path):
    """Before: 200-character site-packages/... lines in pads regress, the report's study row
    and runs list's overrides (an absolute TLE path)."""
    from pads_models.regression import regress

    outcome = regress(["builtin:budget/table_3_1"])
    assert {c.study for c in outcome.checks} == {"builtin:budget/table_3_1"}
    cli = Pads(tmp_path / "db")
    shutil.copy(installed / "availability" / "iss_2008.tle", "iss_2008.tle")
    assert (
        cli(
            "availability", "--tle", os.path.abspath("iss_2008.tle"), "--duration", "1 hr"
        ).exit_code
        == 0
    )
    listed = cli("runs", "list")
    assert 'file: "iss_2008.tle"' in listed.stdout and str(tmp_path) not in listed.stdout
    run_id = listed.stdout.splitlines()[1].split()[0]
    manifest = json.loads((cli.db / "runs" / run_id / "manifest.json").read_text())
    assert manifest["study_file"] == "builtin:availability/baseline"
    assert cli("report", run_id, "-o", "page.html").exit_code == 0
    page = open("page.html").read()
    row = re.search(r"<th>study</th><td>(.*?)</td>", page).group(1)
    assert row == 'baseline <span class="note">builtin:availability/baseline</span>'
    assert str(installed) not in row
    overrides = re.search(r"<th>overrides</th><td>(.*?)</td>", page).group(1)
    assert "iss_2008.tle" in overrides and str(tmp_path) not in overrides
    shown_run = cli("runs", "show", run_id).stdout
    assert "study_file       builtin:availability/baseline" in shown_run
    assert 'file: "iss_2008.tle"' in shown_run and str(tmp_path) not in shown_run
    stored = pads.open_database(cli.db).run(run_id)
    assert stored.study().folder == (installed / "availability").resolve()


def test_an_older_manifest_with_an_absolute_path_is_shown_by_name(installed):
    old = str(installed / "budget" / "pads_baseline.yaml")
    assert builtin.shown(old) == "builtin:budget/pads_baseline"


# --------------------------------------------------------------------------- distribution


def test_the_distribution_name_is_ours_and_every_install_hint_uses_it():
    """Before: pip install 'pads[dask]' installed an unrelated 2014 PyPI package."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["name"] == pads.DISTRIBUTION == "pads-attitude"
    assert project["scripts"] == {"pads": "pads_cli.main:main"}
    files = [
        p
        for pattern in (
            "pads_models/**/*.py",
            "pads_cli/**/*.py",
            "scripts/*.py",
            "*.md",
            "docs/*.md",
        )
        for p in ROOT.glob(pattern)
    ]
    for path in files:
        text = path.read_text()
        assert not re.search(r"install\s+'?pads(\[|\s|'|$)", text), path
    from pads_models.execution import DASK_EXTRA

    assert "pip install 'pads-attitude[dask]'" in DASK_EXTRA


def test_the_wheel_check_finds_the_wheel_of_the_distribution():
    """A wheel's file name carries the distribution name normalised (PEP 427/503:
    pads_attitude-0.1.0-cp311-cp311-linux_x86_64.whl); scripts/dev.py's wheel check, which
    builds and installs it, globs for that."""
    normalised = re.sub(r"[-_.]+", "_", pads.DISTRIBUTION).lower()
    assert f'glob("{normalised}-*.whl")' in (ROOT / "scripts" / "dev.py").read_text()


def test_a_tle_file_of_the_built_in_studies_by_name(pads, tmp_path):
    """--tle and a study's orbit.file take builtin:NAME as a study file does; the run records
    the name, not a path of this machine; nothing outside the shipped studies is reachable."""
    out = pads.json(
        "availability", "--tle", "builtin:availability/iss_2008.tle", "--duration", "1h"
    )
    manifest = json.loads((pads.runs()[0] / "manifest.json").read_text())
    assert "builtin:availability/iss_2008.tle" in " ".join(manifest["overrides"])
    assert "/" + "tmp" not in " ".join(manifest["overrides"]) and out["orbit"]
    study = tmp_path / "iss.yaml"
    study.write_text(
        "schema: pads-availability/1\nbase: builtin:availability/tle_iss\n"
        "orbit: {type: tle, file: 'builtin:availability/iss_2008.tle'}\n"
    )
    assert pads("availability", str(study), "--duration", "1h", "--no-save").exit_code == 0
    for name in ("builtin:availability/nope.tle", "builtin:../../../etc/passwd.tle"):
        result = pads("availability", "--tle", name, "--no-save")
        assert (
            result.exit_code == 2
            and "no such file among the built-in studies" in result.stderr
            and len(result.stderr.strip().splitlines()) == 1
        ), result.stderr


def test_a_copy_is_never_written_into_the_study_database(here, monkeypatch):
    monkeypatch.setenv("PADS_DB", str(here.db))
    assert here("budget").exit_code == 0
    run = here.runs()[0]
    before = tree_digest(here.db)
    for target in (run / "manifest.json", here.db / "pads-db.json", run):
        one_line_error(
            studies(here, "copy", "budget/pads_baseline", str(target), "--force"),
            2,
            "inside the study database",
        )
    assert tree_digest(here.db) == before


def test_an_installed_pads_lists_and_runs_its_systems(installed, tmp_path, monkeypatch):
    """What the wheel check (scripts/dev.py) runs on a built-in system, here on the studies as
    an installed pads has them: the wheel's package data holds every system file, the list
    shows them, and each command runs from an empty folder, writing nothing."""
    import fnmatch
    import importlib.util

    setuptools = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    patterns = setuptools["package-data"]["pads_models._data.studies"]
    for path in (ROOT / "studies" / "systems").glob("*.yaml"):
        relative = path.relative_to(ROOT / "studies").as_posix()
        assert any(fnmatch.fnmatch(relative, p) for p in patterns), relative
    spec = importlib.util.spec_from_file_location("pads_dev", ROOT / "scripts" / "dev.py")
    dev = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(dev)
    empty = tmp_path / "project" / "empty"
    empty.mkdir()
    monkeypatch.chdir(empty)
    cli = Pads(empty / "db")
    listed = cli("studies", "list", db=False)
    assert listed.exit_code == 0 and "systems/pads_1977 " in listed.stdout
    assert dev.UNSAVED_WHEEL_COMMANDS
    for args in dev.UNSAVED_WHEEL_COMMANDS:
        assert "--system" in args and "--no-save" in args
        result = cli(*args, db=False)
        assert result.exit_code == 0, result.stderr
        assert "Traceback" not in result.stderr
    assert os.listdir(empty) == []
