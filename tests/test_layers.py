"""The package's import layers (DEVELOPERS.md, Rules): a module imports only
from its own layer or below, so there is no import circle between layers."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

import coaster_exudyn

PKG = Path(coaster_exudyn.__file__).parent
LAYERS = [
    {"errors", "schema", "vec3", "__init__"},
    {"tracks", "contact", "excitation", "train"},
    {"ideal"},
    {"analysis"},
    {"real"},
    {"plotting"},
    {"app", "report"},
    {"commands", "cli", "__main__"},
]


def _layer(top):
    for i, names in enumerate(LAYERS):
        if top in names:
            return i
    raise AssertionError(f"{top!r} is in no layer of DEVELOPERS.md")


def _part(name):
    """A name imported from the package itself: a module, or __init__'s."""
    return name if (PKG / name).is_dir() or (PKG / f"{name}.py").is_file() else "__init__"


def _targets(path):
    """Top-level package parts (e.g. 'analysis') that ``path`` imports."""
    rel = path.relative_to(PKG).parts
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = list(rel[:-1])[:len(rel) - node.level]
                parts = base + (node.module.split(".") if node.module else [])
                yield from (parts[:1] or [_part(a.name) for a in node.names])
            elif node.module and node.module.startswith("coaster_exudyn"):
                parts = node.module.split(".")[1:]
                yield from (parts[:1] or [_part(a.name) for a in node.names])
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("coaster_exudyn."):
                    yield a.name.split(".")[1]


def _top(path):
    rel = path.relative_to(PKG).parts
    return rel[0] if len(rel) > 1 else path.stem


@pytest.mark.parametrize("path", sorted(PKG.rglob("*.py")),
                         ids=lambda p: str(p.relative_to(PKG)))
def test_imports_go_down_the_layers(path):
    own = _layer(_top(path))
    rel = str(path.relative_to(PKG))
    up = sorted({t for t in _targets(path)
                 if _layer(t) > own})
    assert not up, f"{rel} (layer {own}) imports from higher layers: {up}"
