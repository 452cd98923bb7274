"""The layers of the code and which way their dependencies point.

Data flows one way: ``orchestrate`` writes run directories, ``analysis`` reads them and
never imports ``orchestrate``. The orchestrator imports from ``analysis`` only the
kernel both share (``analysis.kernel``: the run-directory contract, the outcome set, the
critical catenoid, the friction laws), except the studies, which plot. Inside
``orchestrate`` each layer imports only itself and the layers below it::

    studies > sweep > systems > run > evolver > scene > physics

``physics`` is pure numpy and scipy: it can be tested without Evolver. The top-level
modules are either the base (``paths``, ``files``, ``clean``: they import no layer) or
the front (``__init__``, ``__main__``, ``api``: the command line and the public API, on
top of everything). Imports are read from the source, relative ones resolved against
the importing module's package, so ``from ..run import loop`` is seen like
``from orchestrate.run import loop``.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LAYERS = ["physics", "scene", "evolver", "run", "systems", "sweep", "studies"]
BASE = {"paths", "files", "clean"}
FRONT = {"__init__", "__main__", "api"}
#: What the orchestrator may take from analysis: the kernel.
KERNEL = re.compile(r"^analysis(\.kernel(\..+)?)?$")


def module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def imports(path: Path, source: str | None = None) -> list[str]:
    """The module names ``path`` (or ``source``, as if it were that file) imports,
    relative imports resolved to absolute ones (``from . import x`` gives the package
    and ``package.x``)."""
    me = module_name(path)
    package = me if path.name == "__init__.py" else me.rpartition(".")[0]
    names = []
    text = path.read_text() if source is None else source
    for node in ast.walk(ast.parse(text, str(path))):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)] if node.level > 1 else base
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            names += [module] + [f"{module}.{a.name}" for a in node.names]
    return names


def modules(package: str) -> list[Path]:
    return sorted((ROOT / package).rglob("*.py"))


def test_relative_imports_are_resolved():
    """The check itself: a relative import of a layer above is seen (it was not), and so
    is a base module importing a layer."""
    planted = ROOT / "orchestrate" / "physics" / "planted.py"
    assert "orchestrate.run.engine" in imports(planted, "from ..run import engine\n")
    with pytest.raises(AssertionError, match="from a layer above"):
        check_layers(planted, "from ..run import engine\n")
    with pytest.raises(AssertionError, match="a base module"):
        check_layers(ROOT / "orchestrate" / "paths.py", "from .run import engine\n")


def test_analysis_never_imports_orchestrate():
    bad = [f"{p.relative_to(ROOT)}: {n}" for p in modules("analysis") for n in imports(p)
           if n.split(".")[0] == "orchestrate"]
    assert not bad, bad


def test_orchestrate_takes_only_the_kernel_from_analysis():
    bad = []
    for p in modules("orchestrate"):
        if p.parent.name == "studies":
            continue
        bad += [f"{p.relative_to(ROOT)}: {n}" for n in imports(p)
                if n.split(".")[0] == "analysis" and not KERNEL.match(n)]
    assert not bad, bad


def test_the_kernel_imports_nothing_else_of_the_project():
    for p in modules("analysis/kernel"):
        for name in imports(p):
            top = name.split(".")[0]
            assert top not in ("orchestrate",) and (top != "analysis" or
                                                    name.startswith("analysis.kernel")), \
                f"{p.relative_to(ROOT)}: {name}"


def layer(path: Path) -> int | str:
    """Rank of the layer a module of ``orchestrate`` belongs to, or "base" / "front" for
    a top-level module."""
    rel = path.relative_to(ROOT / "orchestrate").parts
    if len(rel) == 1:
        stem = path.stem
        assert stem in BASE | FRONT, f"orchestrate/{path.name} is in no layer: add it to " \
                                     "BASE or FRONT, or move it into a layer"
        return "base" if stem in BASE else "front"
    return LAYERS.index(rel[0])


def check_layers(path: Path, source: str | None = None) -> None:
    mine = layer(path)
    if mine == "front":
        return  # the command line and the public API sit on top
    for name in imports(path, source):
        parts = name.split(".")
        if parts[0] != "orchestrate" or len(parts) < 2:
            continue
        if parts[1] in BASE:
            continue
        assert mine != "base", f"{path.relative_to(ROOT)} (a base module) imports {name}"
        assert parts[1] in LAYERS, f"{path.name} imports {name}, which is in no layer"
        assert LAYERS.index(parts[1]) <= mine, \
            f"{path.relative_to(ROOT)} ({LAYERS[mine]}) imports {name} from a layer above"


@pytest.mark.parametrize("path", modules("orchestrate"), ids=lambda p: str(p.relative_to(ROOT)))
def test_layers_import_downwards(path):
    check_layers(path)


def test_physics_needs_no_evolver_and_no_scene():
    for p in modules("orchestrate/physics"):
        for name in imports(p):
            top = name.split(".")[0]
            assert top in {"__future__", "math", "dataclasses", "numpy", "scipy", "typing",
                           "orchestrate", "fractions", "collections", "analysis"}, f"{p.name}: {name}"
            if top == "orchestrate":
                assert name.startswith("orchestrate.physics"), f"{p.name}: {name}"
            if top == "analysis":
                assert KERNEL.match(name), f"{p.name}: {name}"


@pytest.mark.parametrize("package", ["orchestrate", "analysis"])
def test_modules_stay_small(package):
    sizes = {str(p.relative_to(ROOT)): len(p.read_text().splitlines()) for p in modules(package)}
    big = {k: v for k, v in sizes.items() if v > 410}
    assert not big, f"modules over ~400 lines: {big}"


#: What nothing outside the systems and the scene's kinds may ask: which kind a scene
#: is (a comparison with geometry.kind, or of anything with a kind's name), which wall
#: the film has (the engine asks the system and the wall instead).
def _kind_or_wall() -> re.Pattern:
    from orchestrate.scene.kinds import KINDS

    names = "|".join(KINDS)
    return re.compile(rf"geometry\.kind\s*(==|!=|\bin\b)|(==|!=)\s*[\w.]*geometry\.kind|"
                      rf"(==|!=)\s*[\"']({names})[\"']|[\"']({names})[\"']\s*(==|!=)|"
                      r"has_plate|isinstance\([^)]*,\s*\(?(Plane|Cylinder|Wall)\b")


KIND_OR_WALL = _kind_or_wall()


@pytest.mark.parametrize("path", [p for p in modules("orchestrate")
                                  if p.parent.name != "systems" and p.name != "kinds.py"],
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_nothing_outside_the_systems_branches_on_a_kind_or_a_wall(path):
    hits = [f"{path.relative_to(ROOT)}:{i}: {ln.strip()}"
            for i, ln in enumerate(path.read_text().splitlines(), 1) if KIND_OR_WALL.search(ln)]
    assert not hits, hits


def test_the_kind_and_wall_check_sees_what_it_must():
    for planted in ('if scene.geometry.kind == "ring_rod":', 'has_plate = x',
                    'if isinstance(wall, Cylinder):', 'if "frame" == s.geometry.kind:'):
        assert KIND_OR_WALL.search(planted), planted
