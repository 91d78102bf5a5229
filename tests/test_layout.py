"""The code's organisation, as docs/code.md states it: the layers and what each may import, no
Taichi below the results layer's analysis, short functions, schemes found by name."""

import ast
import re
import subprocess
import sys
from pathlib import Path
from typing import get_args

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "tibm"

# the Taichi kernel builders: one function compiles a family of kernels, each a nested function
KERNEL_BUILDERS = {("fluid/operators.py", "build"), ("ib/transfer.py", "build"), ("fluid/fourier.py", "_build")}
MAX_FUNCTION_LINES = 80
MAX_MODULE_LINES = 400  # a module holds one concept: past this, it holds several


def documented_layers() -> dict[str, int]:
    """Module or package name (relative to tibm, with a trailing / for a package) -> layer, from
    the table in docs/code.md."""
    layers = {}
    for line in (ROOT / "docs/code.md").read_text().splitlines():
        m = re.match(r"\| (\d)\. [^|]+\| ([^|]+)\|", line)
        if m:
            for name in re.findall(r"`([^`]+)`", m.group(2)):
                layers[name] = int(m.group(1))
    return layers


def module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE).with_suffix("")
    parts = list(rel.parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def layer_of(module: str, layers: dict[str, int]) -> int | None:
    """The layer of tibm.<module>; None for the package's entry points (tibm, tibm.__main__)."""
    if module in ("", "__main__"):
        return None
    top = module.split(".")[0]
    return layers.get(f"{top}/", layers.get(top))


def internal_imports(path: Path) -> set[str]:
    """The tibm modules a file imports (relative to tibm), function-local imports included."""
    module = module_name(path)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = package.split(".") if package else []
            base = base[:len(base) - (node.level - 1)] if node.level > 1 else base
            target = ".".join(base + ([node.module] if node.module else []))
            out |= {f"{target}.{a.name}".strip(".") for a in node.names} if node.module is None else {target}
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("tibm."):
            out.add(node.module.removeprefix("tibm."))
    return out


def test_every_module_is_in_a_documented_layer():
    layers = documented_layers()
    assert len(set(layers.values())) == 5
    missing = [module_name(p) for p in PACKAGE.rglob("*.py") if module_name(p) not in ("", "__main__")
               and layer_of(module_name(p), layers) is None]
    assert not missing, f"modules docs/code.md does not place in a layer: {missing}"


def test_imports_point_down_the_layers():
    layers = documented_layers()
    upward = []
    for path in PACKAGE.rglob("*.py"):
        own = layer_of(module_name(path), layers)
        if own is None:
            continue
        for target in internal_imports(path):
            if target == "":
                continue
            theirs = layer_of(target, layers)
            assert theirs is not None, (path, target)
            if theirs > own:
                upward.append(f"{module_name(path)} (layer {own}) imports {target} (layer {theirs})")
    assert not upward, "\n".join(upward)


def test_analysis_ml_and_study_do_not_import_taichi():
    code = ("import sys, tibm.analysis, tibm.analysis.dataset, tibm.analysis.figures, tibm.ml.cli, tibm.ml.report, "
            "tibm.ml.interaction, tibm.study; print(sorted(m for m in sys.modules if m.split('.')[0] == 'taichi'))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def function_lengths():
    """(file, name, lines) of every function outside the kernel builders (nested ones included)."""
    out = []
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE).as_posix()
        tree = ast.parse(path.read_text())
        builders = [n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef) and (rel, n.name) in KERNEL_BUILDERS]
        inside = {id(m) for b in builders for m in ast.walk(b)}
        out += [(rel, n.name, n.end_lineno - n.lineno + 1) for n in ast.walk(tree)
                if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)) and id(n) not in inside]
    return out


def test_no_function_outside_the_kernel_builders_is_longer_than_80_lines():
    lengths = function_lengths()
    assert len(lengths) > 300  # the walk found the package
    long = [f"{f}: {name} ({n} lines)" for f, name, n in lengths if n > MAX_FUNCTION_LINES]
    assert not long, "\n".join(long)


def test_no_module_outside_the_kernel_builders_is_longer_than_400_lines():
    builders = {f for f, _ in KERNEL_BUILDERS}
    sizes = {path.relative_to(PACKAGE).as_posix(): len(path.read_text().splitlines()) for path in PACKAGE.rglob("*.py")}
    assert len(sizes) > 100 and max(sizes[f] for f in builders) > 0
    long = [f"{f}: {n} lines" for f, n in sorted(sizes.items()) if n > MAX_MODULE_LINES and f not in builders]
    assert not long, "\n".join(long)


def import_graph() -> dict[str, set[str]]:
    """tibm module -> the tibm modules it imports (function-local imports included; a name taken
    from a module counts as the module)."""
    modules = {module_name(p) for p in PACKAGE.rglob("*.py")} - {"__main__"}
    graph = {}
    for path in PACKAGE.rglob("*.py"):
        me = module_name(path)
        if me == "__main__":
            continue
        targets = set()
        for target in internal_imports(path):
            while target and target not in modules:
                target = target.rpartition(".")[0]
            if target != me:
                targets.add(target)
        graph[me] = targets
    return graph


def test_there_is_no_import_cycle():
    graph = import_graph()
    assert {"io", "output.xdmf", "output.hdf5", "files"} <= graph.keys()
    state, cycles = {}, []

    def visit(node, stack):
        state[node] = "open"
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == "open":
                cycles.append(" -> ".join(stack[stack.index(nxt):] + [nxt]))
            elif nxt not in state:
                visit(nxt, stack)
        stack.pop()
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node, [])
    assert not cycles, "\n".join(cycles)


def test_registries_and_the_scene_choices_agree():
    from tibm import coupling
    from tibm.config import IB
    from tibm.ib import delta, support

    assert list(coupling.SCHEMES)[0] == IB().coupling == "implicit"
    for name in coupling.SCHEMES:
        assert IB(coupling=name).coupling == name
    assert set(get_args(IB.model_fields["delta"].annotation)) == {*support.GRID_TIED, "gaussian"} == {*delta.DELTA_KERNELS, "gaussian"}
    for name, scheme in coupling.SCHEMES.items():
        assert scheme.name == name and issubclass(scheme, coupling.CouplingScheme) and scheme.order > 0
    from tibm.config import Output
    from tibm.output import WRITERS, OutputWriter

    assert list(WRITERS) == list(get_args(get_args(Output.model_fields["formats"].annotation)[0])) == Output().formats
    assert all(cls.name == name and issubclass(cls, OutputWriter) for name, cls in WRITERS.items())


def test_an_unknown_coupling_lists_the_registered_ones():
    from types import SimpleNamespace

    from tibm import coupling

    with pytest.raises(ValueError, match="ib.coupling: got 'nope'; allowed are implicit, damped, explicit"):
        coupling.build(SimpleNamespace(ib=SimpleNamespace(coupling="nope")), None)
