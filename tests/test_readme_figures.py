"""The measured figures README.md quotes are the recorded ones: each time agrees with its
benchmarks/RESULTS-*.md file at the README's printed precision, names the machine and the load
that file records, and the `pads regress` counts are also what the checkout holds (every study
with expectations, one check per expectation).  Nothing is timed here."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _flat(text: str) -> str:
    """Whitespace collapsed, so a phrase may wrap anywhere."""
    return " ".join(text.split())


README = _flat((ROOT / "README.md").read_text())


def readme(pattern: str) -> re.Match:
    m = re.search(pattern, README)
    assert m, f"README.md no longer says: {pattern}"
    return m


def recorded(name: str, pattern: str) -> re.Match:
    m = re.search(pattern, _flat((ROOT / "benchmarks" / f"RESULTS-{name}.md").read_text()))
    assert m, f"benchmarks/RESULTS-{name}.md no longer records: {pattern}"
    return m


def same(quoted: str, value: float) -> bool:
    """The README's number is the recorded one rounded to the README's decimals."""
    decimals = len(quoted.partition(".")[2])
    return float(quoted) == round(value, decimals)


def test_regress_counts_are_what_the_checkout_holds():
    from pads_models import api
    from pads_models.regression import study_files
    from pads_models.study.builtin import shown

    files = study_files()
    checks = sum(len(api.load_study(shown(f)).expectations.metrics) for f in files)
    said = readme(r"`pads regress` runs every such study \((\d+) of them, (\d+) checks")
    out = readme(r"(\d+) passed, 0 failed \((\d+) studies, ([\d.]+) s\)")
    rows = re.findall(
        r"\| \d+ \| (\d+) \| (\d+) \| 0 \|",
        _flat((ROOT / "benchmarks/RESULTS-regress.md").read_text()),
    )
    assert rows, "benchmarks/RESULTS-regress.md records no run"
    expected = (str(len(files)), str(checks))
    hint = "run benchmarks/regress.py, then update RESULTS-regress.md and README.md"
    assert said.groups() == expected, hint
    assert (out.group(2), out.group(1)) == expected, hint
    assert set(rows) == {expected}, hint


def test_regress_time_machine_and_load():
    said = readme(
        r"sized for CI: ([\d.]+) s, ([\d.]+) s of CPU, on the project's 2-core "
        r"(.+?) sandbox at load average ([\d.]+) to ([\d.]+), "
        r"benchmarks/RESULTS-regress\.md"
    )
    out = readme(r"\d+ passed, 0 failed \(\d+ studies, ([\d.]+) s\)")
    rec = recorded(
        "regress",
        r"\| median \| \| \| \| \*\*([\d.]+) s\*\* \| [\d.]+ s \| "
        r"\*\*([\d.]+) s\*\* \|",
    )
    machine = recorded("regress", r"\(2 cores, (.+?), Python")
    load = recorded("regress", r"([\d.]+) before and ([\d.]+) after")
    assert same(said.group(1), float(rec.group(1))) and same(out.group(1), float(rec.group(1)))
    assert same(said.group(2), float(rec.group(2)))
    assert said.group(3) == machine.group(1)
    assert (said.group(4), said.group(5)) == load.groups()


def test_quick_start_times():
    said = readme(
        r"on the project's 2-core (.+?) sandbox at load average ([\d.]+) to ([\d.]+) "
        r"\(other work on the same two cores\), with pip's download cache warm, about "
        r"(\d+) seconds for the first and (\d+) minutes for the second"
    )
    run = recorded("first-run", r"`python3 scripts/dev\.py run` [^|]*\| (\d+) s \|")
    test = recorded("first-run", r"`python3 scripts/dev\.py test` [^|]*\| (\d+) s \|")
    fresh = r"Fresh clone \(`benchmarks/first_run\.py --setup-only`, .*?"
    machine = recorded("first-run", fresh + r"2-core sandbox \((.+?), Python")
    load = recorded("first-run", fresh + r"load average ([\d.]+) before and ([\d.]+) after")
    assert int(said.group(4)) == int(run.group(1))
    assert int(said.group(5)) == round(int(test.group(1)) / 60)
    assert said.group(1) == machine.group(1)
    assert (said.group(2), said.group(3)) == load.groups()


def test_simulation_times():
    said = readme(
        r"1000 runs of 2 hours took ([\d.]+) s with one worker and ([\d.]+) s with "
        r"`--workers 2` on the project's 2-core (.+?) sandbox at load average ([\d.]+) "
        r"\(([\d-]+), before the search mode; since it, (\d+) s either way on the "
        r"2-core (.+?) sandbox at load average ([\d.]+) to ([\d.]+): "
        r"benchmarks/RESULTS-simulate\.md\), and ([\d.]+) s with one worker since a batch "
        r"computes two chunks at a time \(a median, against ([\d.]+) s before: "
        r"benchmarks/RESULTS-memory\.md\)"
    )
    chunks = recorded("memory", r"1,000 x 2 h saved ([\d.]+) s to ([\d.]+) s median")
    two = recorded(
        "simulate",
        r"1000 runs x 2 h, `--workers 2` \(saved\) \| < 15 s \| [\d.]+ s "
        r"\| \*\*([\d.]+) s\*\*",
    )
    one = recorded("simulate", r"1000 runs x 2 h, `--workers 1` \(saved\) \| \| \| ([\d.]+) s")
    first = recorded(
        "simulate",
        r"\(2 cores, (.+?), Python .*? (\d{4}-\d\d-\d\d), load average "
        r"([\d.]+) at the start",
    )
    after = recorded(
        "simulate",
        r"Machine: 2 cores, (.+?) \(`/proc/cpuinfo`\).*?load average "
        r"\(`/proc/loadavg`\) ([\d.]+) to ([\d.]+) during",
    )
    late = recorded(
        "simulate",
        r"1000 runs, `--workers 2` \(saved\) \| [\d.]+ s \| ([\d.]+) s \|"
        r".*?1000 runs, `--workers 1` \(saved\) \| [\d.]+ s \| ([\d.]+) s",
    )
    assert same(said.group(1), float(one.group(1))) and same(said.group(2), float(two.group(1)))
    assert (said.group(3), said.group(5), said.group(4)) == first.groups()
    assert all(same(said.group(6), float(t)) for t in late.groups())
    assert (said.group(7), said.group(8), said.group(9)) == after.groups()
    assert (said.group(11), said.group(10)) == chunks.groups()


def test_covariance_time():
    said = readme(
        r"in ([\d.]+) s of computation \(the median on the project's 2-core (.+?) "
        r"sandbox at load average ([\d.]+) to ([\d.]+), "
        r"benchmarks/RESULTS-covariance\.md\)"
    )
    row = recorded(
        "covariance",
        r"`covariance\.analyse\(\)`, 2-hour baseline [^|]*\| < 0\.2 s "
        r"\| [\d.]+ s \| \*\*([\d.]+) s\*\*",
    )
    header = recorded(
        "covariance",
        r"the 2-core sandbox \((.+?), Python.*?load average "
        r"([\d.]+) at the start and ([\d.]+) at the end",
    )
    assert same(said.group(1), float(row.group(1)))
    assert said.groups()[1:] == header.groups()


def test_report_time():
    said = readme(
        r"takes ([\d.]+) s of CPU, ([\d.]+) s wall on the project's 2-core (.+?) "
        r"sandbox at load average ([\d.]+) \(benchmarks/RESULTS-report\.md\)"
    )
    row = recorded(
        "report",
        r"final version \(with the contributions table\), 5 runs at load "
        r"average ([\d.]+), wall \| < 3 s \| [\d.]+ s \| ([\d.]+) s \| "
        r"[\d.]+ s \| \| the same, CPU \| \| [\d.]+ s \| ([\d.]+) s",
    )
    machine = recorded("report", r"\(2 cores, (.+?), Python")
    load, wall, cpu = row.groups()
    assert same(said.group(1), float(cpu)) and same(said.group(2), float(wall))
    assert (said.group(3), said.group(4)) == (machine.group(1), load)


def test_monte_carlo_start_up_times():
    said = readme(
        r"200 runs of 1 h,\s+saved, take ([\d.]+) s \(a median of 7; the fastest ([\d.]+) s\) "
        r"on the AMD EPYC sandbox"
    )
    ab = recorded(  # the newest section's A/B of the tree against the one before it
        "startup", r"([\d.]+) s median \(([\d.]+) s min\) in the A/B, against [\d.]+ s for"
    )
    assert all(same(q, float(r)) for q, r in zip(said.groups(), ab.groups(), strict=True))
