"""The package's layers: imports point down only, and the core needs no adapter library.

Oracle: the import statements themselves, read from the source (every
``import`` and ``from ... import``, at any depth, lazy ones included).
"""

import ast
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "flexlink"

#: Rank of each part of the package; a module may import its own rank and below.
#: The adapters sit side by side on top.
RANKS = {
    "_checks": 0,
    "_threads": 0,
    "_progress": 0,
    "beam": 0,
    "state": 0,
    "fe": 1,
    "motion": 1,
    "io": 1,
    "analysis": 2,
    "cases": 2,
    "transient": 3,
    "engine": 4,
    "viewer": 4,
    "rotor": 4,
    "cli": 5,
    "__main__": 5,
    "__init__": 6,
}
#: Third-party libraries only one adapter may import.
ONLY_IN = {"pinocchio": "engine", "numba": "engine", "meshcat": "viewer"}


def _part(path: Path) -> str:
    rel = path.relative_to(PACKAGE)
    return rel.parts[0] if len(rel.parts) > 1 else rel.stem


def _imports(path: Path):
    """(target part inside flexlink or None, top-level module name, line) of each import."""
    tree = ast.parse(path.read_text(), filename=str(path))
    rel = path.relative_to(PACKAGE)
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                top = alias.name.split(".")[0]
                inner = (
                    alias.name.split(".")[1] if top == "flexlink" and "." in alias.name else None
                )
                yield inner, top, node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                top = (node.module or "").split(".")[0]
                parts = (node.module or "").split(".")
                yield (parts[1] if top == "flexlink" and len(parts) > 1 else None), top, node.lineno
                continue
            # relative: resolve against the module's package
            base = list(rel.parts[:-1])
            up = node.level - 1
            base = base[: len(base) - up] if up else base
            target = base + (node.module.split(".") if node.module else [])
            if target:
                yield target[0], "flexlink", node.lineno
            else:  # "from . import x" (or "from .. import x") at the package root
                for alias in node.names:
                    yield alias.name, "flexlink", node.lineno


def test_imports_point_down_only():
    bad = []
    for path in sorted(PACKAGE.rglob("*.py")):
        part = _part(path)
        rank = RANKS[part]
        for target, top, line in _imports(path):
            if top in ONLY_IN and ONLY_IN[top] != part:
                bad.append(f"{path.relative_to(PACKAGE)}:{line} imports {top}")
            if top == "flexlink" and target is not None and target in RANKS:
                if RANKS[target] > rank:
                    bad.append(
                        f"{path.relative_to(PACKAGE)}:{line} ({part}, layer {rank}) imports "
                        f"{target} (layer {RANKS[target]})"
                    )
    assert not bad, "imports against the layers:\n" + "\n".join(bad)


def test_every_part_has_a_rank():
    parts = {_part(p) for p in PACKAGE.rglob("*.py")}
    assert parts <= set(RANKS), parts - set(RANKS)


def test_import_flexlink_needs_no_adapter_library():
    code = (
        "import sys, flexlink; "
        "bad = [m for m in ('pinocchio', 'numba', 'meshcat', 'matplotlib') if m in sys.modules]; "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=PACKAGE.parent
    )
    assert done.returncode == 0, done.stdout + done.stderr


def test_the_wheel_lists_every_package():
    # Oracle: the source tree. pyproject.toml names the packages explicitly (robots/ is
    # mapped to flexlink.robots), so a new package must be added there to be installed.
    import tomllib

    root = PACKAGE.parent
    listed = set(
        tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]
    )
    found = {
        "flexlink" + "".join("." + p for p in d.relative_to(PACKAGE).parts)
        for d in [PACKAGE, *PACKAGE.rglob("*")]
        if d.is_dir() and (d / "__init__.py").exists()
    }
    assert found | {"flexlink.robots"} == listed
    assert (root / "robots" / "__init__.py").exists()


#: Parts of one rank that must not import each other (siblings on the same floor).
SIBLINGS = ({"fe", "motion", "io"}, {"engine", "viewer", "rotor"})


def _module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE).with_suffix("")
    parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
    return ".".join(("flexlink", *parts))


def _imported_names(path: Path):
    """(module imported, names taken from it, line) of each ``from X import a, b``, resolved."""
    tree = ast.parse(path.read_text(), filename=str(path))
    package = (
        _module_name(path) if path.name == "__init__.py" else _module_name(path).rsplit(".", 1)[0]
    )
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)] if node.level > 1 else base
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            yield module, [a.name for a in node.names], node.lineno


def test_siblings_do_not_import_each_other():
    # fe/, motion/ and io/ stand side by side above the base, as do the adapters
    bad = []
    for path in sorted(PACKAGE.rglob("*.py")):
        part = _part(path)
        for group in SIBLINGS:
            if part not in group:
                continue
            for target, top, line in _imports(path):
                if top == "flexlink" and target in group and target != part:
                    bad.append(f"{path.relative_to(PACKAGE)}:{line} ({part}) imports {target}")
    assert not bad, "sibling imports:\n" + "\n".join(bad)


def test_no_private_name_is_imported_across_files():
    # what two files share is public inside the package: no `from .x import _name`
    # (a private module, such as _checks, is the package's own: importing it is fine)
    modules = {_module_name(p) for p in PACKAGE.rglob("*.py")}
    bad = []
    for path in sorted(PACKAGE.rglob("*.py")):
        for module, names, line in _imported_names(path):
            if not module.startswith("flexlink"):
                continue
            for name in names:
                if f"{module}.{name}" in modules:
                    continue
                if name.startswith("_") and not name.startswith("__"):
                    bad.append(f"{path.relative_to(PACKAGE)}:{line} imports {name} from {module}")
    assert not bad, "private names imported across files:\n" + "\n".join(bad)


def test_no_import_circle():
    # Oracle: the graph of module-level imports between the package's modules (lazy
    # imports inside functions included: a circle through them still couples two files)
    modules = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    graph = {}
    for name, path in modules.items():
        deps = set()
        for module, names, _ in _imported_names(path):
            for cand in [f"{module}.{n}" for n in names] + [module]:
                if cand in modules and cand != name:
                    deps.add(cand)
                    break
        graph[name] = deps

    # a package's __init__ re-exporting its modules is not a circle with them
    def edges(name):
        return {
            d for d in graph[name] if not (name.startswith(d + ".") or d.startswith(name + "."))
        }

    state, cycle = {}, []

    def visit(node, stack):
        state[node] = 1
        for nxt in edges(node):
            if state.get(nxt) == 1:
                cycle.extend(stack[stack.index(nxt) :] + [nxt] if nxt in stack else [node, nxt])
                return True
            if nxt not in state and visit(nxt, stack + [nxt]):
                return True
        state[node] = 2
        return False

    for node in sorted(graph):
        if node not in state and visit(node, [node]):
            break
    assert not cycle, "import circle: " + " -> ".join(cycle)
