"""Every documented command runs as the docs say: each `$ pads ...` or `pads ...` line of
README.md and docs/*.md and each example of the `--help` texts is run (in a scratch folder
beside the studies, against a scratch database), its exit status checked against what the
doc implies (an error shown, or said in its comment, means 2) and, where the doc quotes the
output of a deterministic command, every quoted line found in what it prints (an excerpt may
skip lines; '...' marks an elision; numbers below 1e-12 are rounding noise and compare as
zero).  Commands run in-process (click's runner: the same exit statuses and streams, without
paying the imports 90 times); Monte Carlo examples at small sizes (2 runs of 20 min); the few
that cannot run here are skipped with the reason printed."""

from __future__ import annotations

import json
import re
import shlex
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
SMALL_SIMULATION = ["--set", "run.runs=2", "--set", "run.duration=20 min"]
SKIP = {  # a fragment of the command -> why it cannot run in a test
    "--scheduler tcp://": "needs a Dask scheduler at that address",
    "--update-baselines": "rewrites the accepted baselines in the checkout",
    "dask scheduler": "starts a Dask cluster by hand",
    "dask worker": "starts a Dask cluster by hand",
}
# what the database holds decides these outputs; only their exit status is checked
STATEFUL = {"simulate", "runs", "compare", "query", "regress", "plot", "export"}
RUN_ID = re.compile(r"^(\d{8}T\d{4,6}(-[a-z]+(-[a-z]+)*(-[0-9a-f]{8})?)?|RUN_[A-Z])$")


def _commands_in(text: str, origin: str) -> list[dict]:
    """Commands of a text: {command, output, origin}; continuation lines (a trailing
    backslash, or quotes still open) are joined."""
    out, lines, i = [], text.splitlines(), 0
    while i < len(lines):
        line = lines[i].strip()
        if not (line.startswith("$ pads ") or line.startswith("pads ")):
            i += 1
            continue
        command = line[2:] if line.startswith("$ ") else line
        shown_output = line.startswith("$ ")
        i += 1
        while i < len(lines) and (command.endswith("\\") or not _balanced(command)):
            command = command.rstrip("\\").rstrip() + " " + lines[i].strip()
            i += 1
        output = []
        while shown_output and i < len(lines) and not lines[i].startswith("$ "):
            output.append(lines[i])
            i += 1
        out.append(
            {"command": command, "output": [o for o in output if o.strip()], "origin": origin}
        )
    return out


def _balanced(command: str) -> bool:
    try:
        shlex.split(command, comments=True)
        return True
    except ValueError:
        return False


SHELL_FENCES = ("", "console", "bash", "sh", "shell")


def code_blocks(text: str) -> list[tuple[str, str]]:
    """(language, body) of every fenced block, fences paired in order (a ```yaml block's
    closing fence is not the opening of the next)."""
    blocks, language, body = [], None, []
    for line in text.splitlines():
        fence = line.strip()
        if language is None and fence.startswith("```"):
            language, body = fence[3:].strip(), []
        elif language is not None and fence == "```":
            blocks.append((language, "\n".join(body) + "\n"))
            language = None
        elif language is not None:
            body.append(line)
    return blocks


def doc_examples() -> list[dict]:
    found = []
    for path in DOCS:
        for language, block in code_blocks(path.read_text()):
            if language in SHELL_FENCES:
                found += _commands_in(block, path.name)
    return found


def help_examples() -> list[dict]:
    from click.testing import CliRunner

    from pads_cli.main import cli, commands

    found = []
    names = (
        [[n] for n in commands()]
        + [["runs", s] for s in ("list", "show", "rm", "gc")]
        + [["studies", s] for s in ("list", "show", "copy")]
    )
    for name in names:
        text = CliRunner().invoke(cli, [*name, "--help"]).output
        examples = text.split("Examples:", 1)[1] if "Examples:" in text else ""
        found += _commands_in(examples, f"pads {' '.join(name)} --help")
    return found


def _unique(examples: list[dict]) -> list[dict]:
    """An example shown twice without output (a doc and a --help) runs once."""
    seen, out = set(), []
    for e in examples:
        key = shlex.split(e["command"], comments=True) if not e["output"] else id(e)
        if str(key) not in seen:
            seen.add(str(key))
            out.append(e)
    return out


EXAMPLES = _unique(doc_examples() + help_examples())


def _id(example: dict) -> str:
    return f"{example['origin']}: {example['command'][:70]}"


def _pads(args: list[str], input: str | None = None):
    from click.testing import CliRunner

    from pads_cli.main import cli

    return CliRunner().invoke(cli, args, input=input, prog_name="pads")


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    """A folder with the studies beside it and a database of two runs of each kind the
    examples name by id; the working folder and PADS_DB point there while the examples run."""
    folder = tmp_path_factory.mktemp("docs")
    (folder / "studies").symlink_to(ROOT / "studies")
    patch = pytest.MonkeyPatch()
    patch.chdir(folder)
    patch.setenv("PADS_DB", str(folder / "db"))
    for args in (
        ["budget"],
        ["budget", "--set", "update_interval=10 min"],
        ["simulate", *SMALL_SIMULATION],
        ["simulate", *SMALL_SIMULATION, "--seed", "2"],
    ):
        assert _pads(args).exit_code == 0
    runs = json.loads(_pads(["runs", "list", "--format", "json"]).stdout)["runs"]
    by_kind: dict[str, list[str]] = {}
    for r in runs:
        by_kind.setdefault(r["kind"], []).append(r["run_id"])
    yield by_kind
    patch.undo()


def _substitute(tokens: list[str], by_kind: dict) -> list[str]:
    """Run ids in an example (a prefix, or RUN_A) become ids of the scratch database: of
    the kind the id names, of one kind for a compare, a budget run otherwise."""
    kind = next((k for t in tokens for k in by_kind if f"-{k}" in t), None)
    if kind is None:
        kind = "simulation" if "table_3_7" in " ".join(tokens) else "budget"
    ids = iter(by_kind[kind] * 3)  # a compare of RUN_A RUN_B gets two different runs
    return [next(ids) if RUN_ID.match(t) else t for t in tokens]


def _normal(line: str) -> str:
    line = re.sub(r"\d{8}T\d{6}-[a-z]+(-[a-z]+)*-[0-9a-f]{8}", "<run>", line)
    line = re.sub(r"[-+]?\d(\.\d+)?e-(1[2-9]|[2-9]\d)\b", "0", line)  # rounding noise
    line = re.sub(r"\S*/studies/", "studies/", line)
    return " ".join(line.split())


@pytest.mark.parametrize("example", EXAMPLES, ids=_id)
def test_documented_command(example, scratch):
    by_kind = scratch
    command = example["command"]
    for fragment, why in SKIP.items():
        if fragment in command:
            pytest.skip(f"{why}: {command}")
    tokens = shlex.split(command, comments=True)
    pipe = tokens.index("|") if "|" in tokens else None
    tokens, after = (tokens[:pipe], tokens[pipe + 1 :]) if pipe is not None else (tokens, [])
    assert tokens[0] == "pads"
    answer = None
    if tokens[1:3] == ["runs", "rm"]:  # removes runs made for it, after a 'y'
        made = [t for t in tokens if RUN_ID.match(t)]
        for _ in made:
            assert _pads(["budget"]).exit_code == 0
        newest = json.loads(_pads(["runs", "list", "--format", "json"]).stdout)["runs"]
        by_kind = {**by_kind, "budget": [r["run_id"] for r in newest[: len(made)]]}
        answer = "y\n"
    tokens = _substitute(tokens[1:], by_kind)
    if tokens[0] == "simulate":
        tokens += SMALL_SIMULATION  # small sizes: 2 runs of 20 minutes
    comment = command.split("#", 1)[1] if "#" in command else ""
    shown_error = any(o.startswith("pads: error:") for o in example["output"])
    expect_error = shown_error or "infeasible" in comment or "error" in comment
    result = _pads(tokens, input=answer)
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception  # a traceback is a defect
    if expect_error:
        assert result.exit_code == 2, (result.exit_code, result.stdout[-500:], result.stderr)
        if shown_error:
            documented = next(o for o in example["output"] if o.startswith("pads: error:"))
            assert _normal(result.stderr.strip().splitlines()[-1]) == _normal(documented)
        return
    assert result.exit_code == 0, (result.stdout[-500:], result.stderr[-1000:])
    if after[:1] == ["jq"]:
        json.loads(result.stdout)  # one JSON object for the pipe
    if tokens[0] not in STATEFUL:  # deterministic: the quoted lines appear
        printed = [_normal(ln) for ln in (result.stdout + result.stderr).splitlines()]
        for quoted in example["output"]:
            if not quoted.strip().startswith("..."):
                assert _normal(quoted) in printed, (
                    f"{example['origin']} quotes a line the command no longer prints"
                )


def test_fences_pair_in_order():
    text = "```yaml\na: 1\n```\n\n```\npads budget\n```\n```console\n$ pads simulate\n```\n"
    assert code_blocks(text) == [
        ("yaml", "a: 1\n"),
        ("", "pads budget\n"),
        ("console", "$ pads simulate\n"),
    ]


def test_the_examples_were_found():
    """The collection itself works: the README tour and every --help have examples."""
    origins = {e["origin"] for e in EXAMPLES}
    assert "README.md" in origins and "pads budget --help" in origins
    assert len(EXAMPLES) > 50
