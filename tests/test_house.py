"""The house holds: layers, no import cycles, functions a reader holds, docstring references."""

from __future__ import annotations

import ast
import importlib
import re
from collections.abc import Iterator
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "pinadapt"

#: The layers of ../shared/design/layout.md: a module imports only from its layer or below.
LAYERS = {
    1: ("exceptions", "_validation", "_files", "_interrupts", "_lazy", "settings"),
    2: ("model", "codegen"),
    3: ("control",),
    4: ("excitation", "identification"),
    5: ("simulation",),
    6: ("scenario", "lesson", "visualization", "plots"),
    7: ("sweeps",),
    8: ("cli",),
    9: ("__init__", "__main__"),
}
#: Most lines of code in a function (docstring, comments and blank lines not counted).
MAX_LINES = 80
#: Most parameters of a function (``self`` and ``cls`` not counted).
MAX_PARAMETERS = 10


def _modules() -> Iterator[tuple[str, Path]]:
    for path in sorted(SRC.rglob("*.py")):
        parts = path.relative_to(SRC).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        yield ".".join(("pinadapt", *parts)), path


def _layer(module: str) -> int:
    parts = module.split(".")
    head = parts[1] if len(parts) > 1 else "__init__"
    for layer, names in LAYERS.items():
        if head in names:
            return layer
    raise AssertionError(f"{module} is in no layer of layout.md")


def _imports(module: str, path: Path, *, typing: bool = True) -> Iterator[tuple[str, int]]:
    """Every pinadapt module ``module`` imports (also inside functions), with its line.

    ``typing=False`` leaves out the imports under ``if TYPE_CHECKING:``, which never run.
    """
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skipped: set[int] = set()
    if not typing:
        for node in ast.walk(tree):
            if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
                skipped |= {id(child) for child in ast.walk(node)}
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base]) if base else ".".join(anchor)
            members = [f"{base}.{alias.name}" for alias in node.names]
            # ``from . import server`` imports the module server, not its package again
            names = [m for m in members if _is_module(m)] or [base]
        else:
            continue
        for name in names:
            if name.startswith("pinadapt") and _is_module(name):
                yield name, node.lineno


def _is_module(name: str) -> bool:
    relative = Path(*name.split(".")[1:])
    return (SRC / relative).with_suffix(".py").is_file() or (SRC / relative).joinpath(
        "__init__.py"
    ).is_file()


def test_no_module_imports_from_a_higher_layer() -> None:
    """Every import runs down the layers (or stays in its own)."""
    upward = []
    for module, path in _modules():
        for target, line in _imports(module, path):
            if target != "pinadapt" and _layer(target) > _layer(module):
                upward.append(f"{path.relative_to(SRC)}:{line} imports {target}")
    assert upward == []


def test_the_library_never_imports_the_lesson() -> None:
    """The lesson is a leaf: only the command line imports it."""
    leaks = [
        f"{path.relative_to(SRC)}:{line}"
        for module, path in _modules()
        if not module.startswith(("pinadapt.lesson", "pinadapt.cli"))
        and module not in ("pinadapt", "pinadapt.__main__")
        for target, line in _imports(module, path)
        if target.startswith("pinadapt.lesson")
    ]
    assert leaks == []


def test_no_import_cycle() -> None:
    """The import graph of the package's modules (lazy imports included) has no cycle."""
    graph: dict[str, set[str]] = {}
    for module, path in _modules():
        imported = _imports(module, path, typing=False)
        graph[module] = {t for t, _ in imported if t != module and t != "pinadapt"}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    cycles: list[list[str]] = []

    def visit(node: str) -> None:  # Tarjan's strongly connected components
        index[node] = low[node] = len(index)
        stack.append(node)
        for nxt in graph.get(node, ()):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    for node in graph:
        if node not in index:
            visit(node)
    assert cycles == []


def _code_lines(lines: list[str], node: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    skip: set[int] = set()
    first = node.body[0]
    value = first.value if isinstance(first, ast.Expr) else None
    if isinstance(value, ast.Constant) and isinstance(value.value, str):
        skip = set(range(first.lineno, (first.end_lineno or first.lineno) + 1))
    count = 0
    for number in range(node.lineno, (node.end_lineno or node.lineno) + 1):
        text = lines[number - 1].strip()
        if number not in skip and text and not text.startswith("#"):
            count += 1
    return count


def test_functions_are_short_and_take_few_parameters() -> None:
    """At most 80 lines of code and 10 parameters, unless a ``#`` reason stands above the def."""
    long = []
    for _, path in _modules():
        lines = path.read_text(encoding="utf-8").splitlines()
        for node in ast.walk(ast.parse("\n".join(lines))):
            if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            a = node.args
            names = [x.arg for x in (*a.posonlyargs, *a.args, *a.kwonlyargs)]
            count = len([n for n in names if n not in ("self", "cls")])
            top = node.decorator_list[0].lineno if node.decorator_list else node.lineno
            reason = top >= 2 and lines[top - 2].strip().startswith("#")
            if _code_lines(lines, node) > MAX_LINES or (count > MAX_PARAMETERS and not reason):
                long.append(f"{path.relative_to(SRC)}:{node.lineno} {node.name}")
    assert long == []


#: Sphinx cross-references to pinadapt in docstrings: ``:role:`~pinadapt.x.y```.
_REFERENCE = re.compile(r":(?:py:)?(mod|class|func|meth|data|attr|exc):`~?(pinadapt[\w.]*)`")


def _references() -> Iterator[tuple[str, str, str]]:
    for _, path in _modules():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
                doc = ast.get_docstring(node, clean=False) or ""
                for role, target in _REFERENCE.findall(doc):
                    yield str(path.relative_to(SRC)), role, target


def _resolves(target: str) -> bool:
    parts = target.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for name in parts[cut:]:
            if not hasattr(obj, name):
                return False
            obj = getattr(obj, name)
        return True
    return False


def test_every_docstring_reference_to_pinadapt_resolves() -> None:
    """Each :mod:/:class:/:func:/:meth: reference to pinadapt… in a docstring imports."""
    dead = sorted({f"{where}: :{role}:`{target}`" for where, role, target in _references()
                   if not _resolves(target)})  # fmt: skip
    assert dead == []


@pytest.mark.parametrize("readme", ["README.md", "benchmarks/README.md"])
def test_readmes_name_no_machine_path_or_issue(readme: str) -> None:
    """The READMEs say how things are: no machine's folders, no issue numbers."""
    text = (SRC.parents[1] / readme).read_text(encoding="utf-8")
    assert re.findall(r"/(?:work|root|home|tmp)/\S+", text) == []
    assert re.findall(r"\b[Ii]ssue \d+|#\d{2,}\b", text) == []


def _private_imports(root: Path) -> Iterator[str]:
    for path in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and (
                node.level or (node.module or "").startswith("pinadapt")
            ):
                for alias in node.names:
                    name = alias.name
                    private = name.startswith("_") and not name.startswith("__")
                    if private and not _is_module(f"pinadapt.{name}"):
                        yield f"{path.name}:{node.lineno} {name}"


@pytest.mark.parametrize("folder", ["src/pinadapt", "tests"])
def test_the_underscore_means_private(folder: str) -> None:
    """No module imports another module's ``_private`` name (private modules may be imported)."""
    assert list(_private_imports(SRC.parents[1] / folder)) == []
