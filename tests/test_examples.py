"""The examples and the Python in the docs run as written (docs/api.md, README.md,
examples/tour.py)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "docs" / "api.md", ROOT / "README.md"]


def python_blocks(path: Path) -> list[str]:
    return re.findall(r"```python\n(.*?)```", path.read_text(), flags=re.S)


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_the_python_in_the_docs_runs(doc, tmp_path, monkeypatch):
    blocks = python_blocks(doc)
    assert blocks, f"{doc.name} has no Python example"
    monkeypatch.chdir(tmp_path)  # no database lands in the checkout
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, f"{doc.name} example", "exec"), namespace)
    if doc.name == "README.md":
        assert namespace["budget"].total.sigma_arcsec == pytest.approx(3.0785, abs=1e-3)
        assert 2.5 < namespace["sim"].metrics.steady_state_rss_arcsec < 5.0


def test_the_tour_runs_from_any_folder(tmp_path):
    out = tmp_path / "figures"
    proc = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "tour.py"), str(out)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    assert "budget total 2.210 arcsec at 5 min, 3.079 at 10 min" in proc.stdout
    assert "gra rises above its allocation at 8.07 min" in proc.stdout
    assert "LEO availability: mean" in proc.stdout and "simulation: steady-state" in proc.stdout
    for name in ("budget_sweep.png", "availability_leo.png", "figure_3_2.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not (tmp_path / "pads-results").exists()  # the tour saves nothing
