"""The codebase's shape: layers that import only downwards, and files and functions a reader can hold.

Layers, lowest first: the shared helpers (errors, util, resources), scene, collision, physics (with the
compiled engine, its implementation), planning, execution and experiments, the API (and the package's
``__init__``), then the command line and the workbench. A module may import its own layer and those below.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RANK = {"errors": 0, "util": 0, "resources": 0, "scene": 1, "collision": 2, "physics": 3, "engine": 3, "planning": 4,
        "execution": 5, "experiments": 5, "api": 6, "": 6, "cli": 7}
MAX_FILE, MAX_FUNCTION = 500, 100
KERNEL = "A compiled kernel, written element by element on purpose"
"""The one line that exempts a function from the function limit: a compiled kernel whose loops stay unsplit for
speed says so in its docstring, with this sentence."""


def _modules():
    for path in sorted((ROOT / "planner").rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        yield path, parts, parts[:-1]


def _layer(parts: tuple[str, ...]) -> str:
    return parts[1] if len(parts) > 1 and parts[1] != "__init__" else ""


def _imports(path: Path, package: tuple[str, ...]):
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = list(package[:len(package) - (node.level - 1)])
                target = base + (node.module.split(".") if node.module else [])
            elif node.module:
                target = node.module.split(".")
            else:
                continue
            if node.module is None:   # from .. import api: the names are modules
                for alias in node.names:
                    yield node.lineno, (*target, alias.name)
            else:
                yield node.lineno, tuple(target)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, tuple(alias.name.split("."))


def test_no_module_imports_a_layer_above_its_own():
    wrong = []
    for path, parts, package in _modules():
        mine = _layer(parts)
        for line, target in _imports(path, package):
            if target[0] in ("workbench", "viser") and RANK[mine] < RANK["cli"]:   # the core never imports the GUI
                wrong.append(f"{path.relative_to(ROOT)}:{line} imports {'.'.join(target)}")
            if target[0] != "planner" or len(target) < 2:
                continue
            theirs = target[1] if target[1] in RANK else ""
            if RANK[theirs] > RANK[mine]:
                wrong.append(f"{path.relative_to(ROOT)}:{line} ({mine or 'planner'}) imports {'.'.join(target)}")
    assert not wrong, "\n".join(wrong)


def test_the_layer_check_sees_an_import_from_above(tmp_path):
    module = tmp_path / "planner" / "planning" / "x.py"
    module.parent.mkdir(parents=True)
    module.write_text("from ..api import plan\nfrom ...workbench import app\n")
    found = list(_imports(module, ("planner", "planning")))
    assert found == [(1, ("planner", "api")), (2, ("workbench",))]
    assert RANK["api"] > RANK[_layer(("planner", "planning", "x"))]


def _lengths(root: Path = ROOT):
    for base in ("planner", "workbench"):
        for path in sorted((root / base).rglob("*.py")):
            name = str(path.relative_to(root))
            text = path.read_text(encoding="utf-8")
            yield name, len(text.splitlines()), MAX_FILE
            for node in ast.walk(ast.parse(text)):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    if KERNEL in (ast.get_docstring(node) or ""):
                        continue
                    yield f"{name}:{node.name}", node.end_lineno - node.lineno + 1, MAX_FUNCTION


def _over(root: Path = ROOT) -> dict[str, int]:
    return {name: n for name, n, limit in _lengths(root) if n > limit}


def test_no_file_is_over_500_lines_and_no_function_over_100():
    over = _over()
    assert not over, f"over the limits ({MAX_FILE} lines a file, {MAX_FUNCTION} a function): {over}"


def test_the_length_check_sees_a_long_file_and_function_and_exempts_a_kernel_that_says_so(tmp_path):
    body = "\n".join(f"    x{i} = {i}" for i in range(101))
    (tmp_path / "planner").mkdir()
    (tmp_path / "planner" / "long.py").write_text(f"def f():\n{body}\n" + "\n" * 400)
    (tmp_path / "planner" / "kernel.py").write_text(f'def g():\n    """{KERNEL}: its loops."""\n{body}\n')
    assert _over(tmp_path) == {"planner/long.py": 502, "planner/long.py:f": 102}
