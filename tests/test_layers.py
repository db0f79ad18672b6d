"""The package's structure is a checked contract: layers (import-linter, also run by
``make test``) and no module reaching into another module's private names."""

import ast
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "simbench"


def _imported_modules(tree: ast.Module) -> dict[str, str]:
    """{local name: module} for every simbench module bound by an import in ``tree``."""
    out = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("simbench") and a.asname:
                    out[a.asname] = a.name
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("simbench"):
            for a in node.names:
                out[a.asname or a.name] = f"{node.module}.{a.name}"
    return out


def private_uses(path: Path) -> list[str]:
    """``from m import _x`` and ``module._x`` uses of another simbench module's private names."""
    tree = ast.parse(path.read_text(), str(path))
    modules = _imported_modules(tree)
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
    bad.write_text("from simbench.bench.sweep import cases\nfrom .x import _hidden\ncases._reset(1)\n")
    assert len(private_uses(bad)) == 2


def test_layer_contracts_hold():
    lint = Path(sys.executable).with_name("lint-imports")
    if not lint.exists() and not shutil.which("lint-imports"):
        pytest.skip("import-linter is not installed (pip install 'simbench[test]')")
    res = subprocess.run([str(lint) if lint.exists() else "lint-imports", "--no-cache"],
                         capture_output=True, text=True, cwd=PACKAGE.parent, timeout=120)
    assert res.returncode == 0, res.stdout[-2000:]
    assert "2 kept, 0 broken" in res.stdout
