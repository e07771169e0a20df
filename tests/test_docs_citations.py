"""Citations of the report's reading: the repository cites docs/report-reading.md (its sections,
anchors and discrepancy-register entries), never reconstruction notes kept outside it, and
every section, anchor and entry it cites exists in the document."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
READING = ROOT / "docs" / "report-reading.md"
SKIP_DIRS = {".git", ".venv", "pads-results", "__pycache__", ".pytest_cache", "build", "dist"}

NUMBER = r"\d+(?:\.\d+)*"
SECTION = re.compile(rf"report-reading\.md(?: Secs?\.)? ({NUMBER})((?:(?:,| and| to) {NUMBER})*)")
ANCHOR = re.compile(r"report-reading\.md#([\w-]+)")
ENTRY = re.compile(r"report-reading\.md (D\d+)\b")
OUTSIDE = [
    re.compile(r"[\w-]+-spec\.md"),  # the notes' file names
    re.compile(r"\bshared/(?:spec|seeds|design)\b"),
]  # the folder they live in


def repository_files() -> list[Path]:
    """Tracked and new (not ignored) files; a walk when git is not there."""
    try:
        out = subprocess.run(
            ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
            cwd=ROOT,
            capture_output=True,
            check=True,
        ).stdout
        names = {n for n in out.decode().split("\0") if n}
        return sorted(ROOT / n for n in names if (ROOT / n).is_file())
    except (OSError, subprocess.CalledProcessError):
        return sorted(
            p
            for p in ROOT.rglob("*")
            if p.is_file() and not SKIP_DIRS & set(p.relative_to(ROOT).parts)
        )


def texts() -> dict[Path, str]:
    found = {}
    for path in repository_files():
        try:
            found[path] = path.read_text(encoding="utf-8")
        except (UnicodeDecodeError, OSError):
            continue  # binary (Parquet, PNG, ...)
    return found


TEXTS = texts()
DOC = READING.read_text(encoding="utf-8")


def _slug(heading: str) -> str:
    """The anchor a Markdown renderer (GitHub) gives a heading."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


HEADINGS = re.findall(r"^#{2,4} (.+)$", DOC, flags=re.M)
SECTIONS = {m.group(1) for h in HEADINGS if (m := re.match(rf"({NUMBER})\.? ", h))}
ANCHORS = set(re.findall(r'<a id="([\w-]+)"></a>', DOC)) | {_slug(h) for h in HEADINGS}
ENTRIES = set(re.findall(r"^\| (D\d+) \|", DOC, flags=re.M))


def citations() -> list[tuple[str, str, str]]:
    """(file, kind, what) of every citation of the document in the repository."""
    found = []
    for path, text in TEXTS.items():
        name = str(path.relative_to(ROOT))
        for m in SECTION.finditer(text):
            numbers = [m.group(1)] + re.findall(NUMBER, m.group(2))
            found += [(name, "section", n) for n in numbers]
        found += [(name, "anchor", a) for a in ANCHOR.findall(text)]
        found += [(name, "entry", e) for e in ENTRY.findall(text)]
    return found


CITATIONS = citations()


def test_the_document_has_its_parts():
    assert {"0.2", "2.5", "4.5", "6.2", "7.6", "10.9", "11", "12"} <= SECTIONS
    assert {"gyro-processing", "error-budget", "servo", "discrepancies"} <= ANCHORS
    assert {f"D{i}" for i in range(1, 28)} <= ENTRIES


def test_the_repository_cites_the_document():
    """Code, studies, tests and docs cite it (so the checks below are not vacuous)."""
    files = {f for f, _, _ in CITATIONS}
    assert len(CITATIONS) > 80
    for part in ("pads_models", "studies", "tests", "docs", "README.md"):
        assert any(f == part or f.startswith(part + "/") for f in files), part


@pytest.mark.parametrize("pattern", OUTSIDE, ids=["spec-notes", "shared-folder"])
def test_no_file_names_the_notes_kept_outside(pattern):
    hits = [
        f"{p.relative_to(ROOT)}:{text.count(chr(10), 0, m.start()) + 1}: {m.group(0)}"
        for p, text in TEXTS.items()
        for m in pattern.finditer(text)
    ]
    assert not hits, "cite docs/report-reading.md instead:\n" + "\n".join(hits)


def test_every_cited_section_anchor_and_entry_exists():
    known = {"section": SECTIONS, "anchor": ANCHORS, "entry": ENTRIES}
    missing = [f"{f}: {kind} {what}" for f, kind, what in CITATIONS if what not in known[kind]]
    assert not missing, "not in docs/report-reading.md:\n" + "\n".join(missing)


def test_the_document_cites_itself_consistently():
    """Its own cross-references (§7.5, D7) and its table of contents resolve."""
    own = set(re.findall(rf"§({NUMBER})", DOC))
    assert own and own <= SECTIONS, own - SECTIONS
    entries = set(re.findall(r"\bD\d+\b", DOC))
    assert entries <= ENTRIES, entries - ENTRIES
    contents = set(re.findall(r"\]\(#([\w-]+)\)", DOC))
    assert contents and contents <= ANCHORS, contents - ANCHORS
