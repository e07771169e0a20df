"""The house rules of the code (docs/design.md), counting the imports inside functions too
(those only for type checking excepted): the library never imports the command line or
click; no module imports itself back through others; the arrows point one way between the
layers: the study files above the kinds, the database, the results and the runner (none of
them imports ``pads_models.study``), the hardware truth models beside the flight software
(neither imports the other; what both need is in ``ground``), and no cycle between the
subpackages and top-level modules of ``pads_models``."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("pads_models", "pads_cli")
BELOW_THE_STUDY = ("kinds", "db", "results", "runner")  # import nothing of pads_models.study


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    return {module_name(p): p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")}


def _type_checking_only(node: ast.AST, parents: dict) -> bool:
    while node in parents:
        node = parents[node]
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            return True
    return False


def imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The modules of ours that ``name`` imports, wherever in the file."""
    tree = ast.parse(path.read_text())
    parents = {child: node for node in ast.walk(tree) for child in ast.iter_child_nodes(node)}
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if _type_checking_only(node, parents):
            continue
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([base] if base else []))
            targets = [
                f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names
            ]
        else:
            continue
        found |= {t for t in targets if t.split(".")[0] in PACKAGES + ("click",)}
    return found


def graph() -> dict[str, set[str]]:
    mods = modules()
    known = set(mods)
    return {name: imports(name, path, known) for name, path in mods.items()}


def cycles(g: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan), and self-imports."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in g.get(v, ()):
            if w not in g:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in g.get(v, ()):
                out.append(sorted(comp))

    for v in g:
        if v not in index:
            visit(v)
    return out


def test_the_import_graph_has_no_cycle():
    assert cycles(graph()) == []


def test_the_library_never_imports_the_command_line_or_click():
    bad = {
        m: sorted(t for t in targets if t.startswith(("pads_cli", "click")))
        for m, targets in graph().items()
        if m.startswith("pads_models")
    }
    assert {m: t for m, t in bad.items() if t} == {}


def test_the_graph_sees_function_level_imports():
    g = graph()
    assert "pads_models.analyses.simulation" in g["pads_models.kinds.simulation"]  # in run()
    assert "pads_models.kinds" in g["pads_models.study.loader"]  # in a function
    assert cycles({"a": {"b"}, "b": {"a"}, "c": set()}) == [["a", "b"]]


def test_study_commands_only_parse_call_and_print():
    """A kind's command module holds no analysis: it imports no model and stays short (300
    lines as the formatter writes them: one line per option keyword of a long signature)."""
    from pads_models.kinds import KINDS

    for kind in (k.identifier for k in KINDS.values()):
        path = ROOT / "pads_cli" / "commands" / f"{kind}.py"
        targets = imports(f"pads_cli.commands.{kind}", path, set(modules()))
        assert not any(
            t.startswith(
                (
                    "pads_models.analyses",
                    "pads_models.hardware",
                    "pads_models.flight",
                    "pads_models.ground",
                )
            )
            for t in targets
        )
        assert len(path.read_text().splitlines()) < 300, path


def layer(module: str) -> str | None:
    """A module's node in the graph of layers: its subpackage of ``pads_models``
    (``pads_models.db``), or the top-level module itself (``pads_models.runner``);
    ``pads_cli`` is one node.  The package itself is none: every import of a submodule runs
    its ``__init__`` (the public names, ``__version__``) first, so importing it is no arrow."""
    parts = module.split(".")
    if parts[0] == "pads_cli":
        return "pads_cli"
    return ".".join(parts[:2]) if parts[0] == "pads_models" and len(parts) > 1 else None


def layer_graph(g: dict[str, set[str]]) -> dict[str, set[str]]:
    out: dict[str, set[str]] = {}
    for m, targets in g.items():
        a = layer(m)
        if a is None:
            continue
        out.setdefault(a, set())
        out[a] |= {layer(t) for t in targets if layer(t) not in (None, a)}
    return out


def violations(g: dict[str, set[str]]) -> set[tuple[str, str]]:
    """The imports against the arrows: of the study package from below it, of the flight
    software from the hardware truth models."""
    below = tuple(f"pads_models.{name}" for name in BELOW_THE_STUDY)
    return {
        (m, t)
        for m, targets in g.items()
        for t in targets
        if (
            any(m == b or m.startswith(f"{b}.") for b in below)
            and (t == "pads_models.study" or t.startswith("pads_models.study."))
        )
        or (m.startswith("pads_models.hardware.") and t.startswith("pads_models.flight"))
    }


def test_the_arrows_point_one_way():
    assert violations(graph()) == set()


def test_the_layers_have_no_cycle():
    assert cycles(layer_graph(graph())) == []


def test_the_rules_see_what_they_forbid():
    g = {
        "pads_models.kinds.x": {"pads_models.study.loader"},
        "pads_models.runner": {"pads_models.study"},
        "pads_models.hardware.gyro": {"pads_models.flight.kalman"},
        "pads_models.study.loader": {"pads_models.kinds", "pads_models.db.store"},
        "pads_models.db.store": {"pads_models.study.builtin"},
        "pads_models.analyses.a": {"pads_models.ground.b"},
    }
    assert violations(g) == {
        ("pads_models.kinds.x", "pads_models.study.loader"),
        ("pads_models.runner", "pads_models.study"),
        ("pads_models.hardware.gyro", "pads_models.flight.kalman"),
        ("pads_models.db.store", "pads_models.study.builtin"),
    }
    assert cycles(layer_graph(g)) == [["pads_models.db", "pads_models.kinds", "pads_models.study"]]
    assert layer("pads_models") is None and layer("pads_models.kinds.kind") == "pads_models.kinds"


def _house() -> dict[str, str]:
    """{entry: its text} of the house list of docs/design.md (the block under ``pads_models``
    in "The house"): the modules and folders that start a line (``units.py, checks.py,``),
    each with that line and those under it."""
    import re

    text = (ROOT / "docs" / "design.md").read_text()
    block = text.split("## The house", 1)[1].split("```", 2)[1]
    entries: dict[str, str] = {}
    heads: list[str] = []
    for line in re.split(r"\npads_models\b.*\n", block, maxsplit=1)[1].splitlines():
        if re.match(r"  [a-z_]", line):
            heads = []
            for token in line.split():
                if not re.fullmatch(r"[a-z_]+(\.py|/),?", token):
                    break
                heads.append(token.rstrip(","))
            entries.update({h: "" for h in heads})
        for h in heads:
            entries[h] += line + "\n"
    return entries


def test_the_house_list_names_every_module():
    """Every subpackage and module of pads_models is in docs/design.md's house list (a
    subpackage's modules in its entry), and every entry is one."""
    import re

    house = _house()
    package = ROOT / "pads_models"
    top = {p.name for p in package.glob("*.py") if p.name != "__init__.py"}
    subpackages = {p.parent.name + "/" for p in package.glob("*/__init__.py")}
    assert set(house) == top | subpackages
    for sub in subpackages:
        words = set(re.findall(r"[a-z_]+", house[sub]))
        folder = package / sub
        modules = {p.stem for p in folder.glob("*.py") if p.name != "__init__.py"}
        modules |= {p.parent.name for p in folder.glob("*/__init__.py")}
        assert modules <= words, (sub, sorted(modules - words))


def test_the_wheel_lists_every_package():
    """pyproject.toml names each package of the tree (setuptools ships only those listed: a
    new subpackage missing from the list installs a wheel that cannot import it)."""
    import tomllib

    listed = set(
        tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]
    )
    tree = {
        ".".join(p.parent.relative_to(ROOT).parts)
        for pkg in PACKAGES
        for p in (ROOT / pkg).rglob("__init__.py")
    }
    assert tree <= listed, sorted(tree - listed)
