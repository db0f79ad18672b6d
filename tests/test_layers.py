"""The package's structure is a checked contract: layers (import-linter, also run by
``make test``) and no module reaching into another module's private names."""

import ast
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "simbench"


def _package_of(path: Path, root: Path = PACKAGE) -> list[str]:
    """The package (dotted parts) a source file under ``root``'s parent resolves its relative
    imports against."""
    try:
        parts = list(path.resolve().relative_to(root.resolve().parent).with_suffix("").parts)
    except ValueError:  # a file outside the package: relative imports resolve to simbench.x
        return ["simbench", "x"]
    return parts[:-1] if parts[-1] != "__init__" else parts[:-1]


def _absolute(node: ast.ImportFrom, package: list[str]) -> str:
    """The absolute module of an ``from ... import`` (relative levels resolved)."""
    if not node.level:
        return node.module or ""
    base = package[:len(package) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _imported_modules(tree: ast.Module, package: list[str] | None = None) -> dict[str, str]:
    """{local name: module} for every simbench module bound by an import in ``tree``
    (relative imports resolved against ``package``)."""
    out = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("simbench") and a.asname:
                    out[a.asname] = a.name
        elif isinstance(node, ast.ImportFrom):
            module = _absolute(node, package or ["simbench"])
            if module.startswith("simbench"):
                for a in node.names:
                    out[a.asname or a.name] = f"{module}.{a.name}"
    return out


def private_uses(path: Path) -> list[str]:
    """``from m import _x`` and ``module._x`` uses of another simbench module's private names."""
    tree = ast.parse(path.read_text(), str(path))
    modules = _imported_modules(tree, _package_of(path))
    bad = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module != "__future__":
            bad += [f"{path.name}:{node.lineno} imports {a.name} from {node.module or '.'}"
                    for a in node.names if a.name.startswith("_") and not a.name.startswith("__")]
        elif (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
              and node.value.id in modules and node.attr.startswith("_")
              and not node.attr.startswith("__")):
            bad.append(f"{path.name}:{node.lineno} uses {node.value.id}.{node.attr}")
    return bad


def test_no_module_imports_another_modules_private_names():
    bad = [b for p in sorted(PACKAGE.rglob("*.py")) for b in private_uses(p)]
    assert bad == []


def test_the_private_name_check_can_fail(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("from simbench.bench.sweep import cases\nfrom .x import _hidden\ncases._reset(1)\n"
                   "from . import exact_flat\nexact_flat._kernel()\n")
    assert len(private_uses(bad)) == 3  # the relative module's private use counts too


def test_layer_contracts_hold():
    lint = Path(sys.executable).with_name("lint-imports")
    if not lint.exists() and not shutil.which("lint-imports"):
        pytest.skip("import-linter is not installed (pip install 'simbench[test]')")
    res = subprocess.run([str(lint) if lint.exists() else "lint-imports", "--no-cache"],
                         capture_output=True, text=True, cwd=PACKAGE.parent, timeout=120)
    assert res.returncode == 0, res.stdout[-2000:]
    assert "4 kept, 0 broken" in res.stdout


def import_graph(root: Path = PACKAGE) -> dict[str, set[str]]:
    """{module: the simbench modules it imports} over every source file under ``root``
    (imports inside functions included: a lazy import is still a dependency; relative
    imports resolved; ``from pkg import sub`` is an edge to ``pkg.sub``)."""
    mods = {}
    for p in root.rglob("*.py"):
        parts = list(p.relative_to(root.parent).with_suffix("").parts)
        mods[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = p
    graph = {m: set() for m in mods}
    for m, p in mods.items():
        package = _package_of(p, root)
        for node in ast.walk(ast.parse(p.read_text(), str(p))):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = _absolute(node, package)
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in mods else base for a in node.names]
            else:
                continue
            for t in targets:
                while t and t not in mods:
                    t = t.rpartition(".")[0]
                if t and t != m:
                    graph[m].add(t)
    return graph


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan, iterative)."""
    index, low, on, stack, out, counter = {}, {}, set(), [], [], [0]
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter[0]
        counter[0] += 1
        stack.append(root)
        on.add(root)
        while work:
            v, it = work[-1]
            for w in it:
                if w not in index:
                    index[w] = low[w] = counter[0]
                    counter[0] += 1
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(graph.get(w, ())))))
                    break
                if w in on:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    if len(comp) > 1:
                        out.append(sorted(comp))
    return out


def test_no_circle_between_modules():
    assert circles(import_graph()) == []


def test_the_circle_check_can_fail(tmp_path):
    pkg = tmp_path / "simbench"
    (pkg / "a").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "a" / "__init__.py").write_text("")
    (pkg / "a" / "x.py").write_text("def f():\n    from .y import g\n")
    (pkg / "a" / "y.py").write_text("from simbench.a import x\n")
    (pkg / "z.py").write_text("from simbench.a import y\n")
    assert circles(import_graph(pkg)) == [["simbench.a.x", "simbench.a.y"]]
