"""The house rules of the code (docs/design.md): the library never imports the command line
or click, and no module imports itself back through others, counting the imports inside
functions too (those only for type checking excepted)."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("pads_models", "pads_cli")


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
