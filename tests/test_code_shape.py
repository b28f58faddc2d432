"""The shape of the package's code (issue 27): no module over 600 lines and no
function over 100 lines, so that each module holds one idea and each function
reads as one named step. The one exception is a compiled kernel (a numba
function) that carries its reason in a comment ``# long: ...`` just above it:
splitting such a kernel can cost a compiled call per step in the hot path."""
from __future__ import annotations

import ast
from pathlib import Path

import coaster_exudyn

PKG = Path(coaster_exudyn.__file__).parent
MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 100
_NUMBA_DECORATORS = {"njit", "jit", "vectorize", "guvectorize", "cfunc", "stencil"}


def _decorator_name(node):
    """``njit`` of ``@njit``, ``@njit(cache=True)``, ``@numba.njit(...)``."""
    if isinstance(node, ast.Call):
        node = node.func
    if isinstance(node, ast.Attribute):
        return node.attr
    return node.id if isinstance(node, ast.Name) else None


def _is_compiled(func):
    return any(_decorator_name(d) in _NUMBA_DECORATORS for d in func.decorator_list)


def _has_reason(func, lines):
    """A ``# long: <reason>`` comment in the comment block right above the
    function's first decorator (or its ``def`` line), with a reason after it."""
    first = min([func.lineno] + [d.lineno for d in func.decorator_list])
    i = first - 2                                # 0-based index of the line above
    while i >= 0 and lines[i].strip().startswith("#"):
        text = lines[i].strip().lstrip("#").strip()
        if text.startswith("long:") and text[len("long:"):].strip():
            return True
        i -= 1
    return False


def shape_offenders(source, name):
    """What in one module's ``source`` breaks the shape rules: a list of
    ``"<name>: <n> lines"`` for the module and ``"<name>:<line> <func>: <n>
    lines"`` for each function (methods and nested functions included)."""
    lines = source.splitlines()
    found = []
    if len(lines) > MAX_MODULE_LINES:
        found.append(f"{name}: {len(lines)} lines (module, at most {MAX_MODULE_LINES})")
    for node in ast.walk(ast.parse(source)):
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        length = node.end_lineno - node.lineno + 1
        if length <= MAX_FUNCTION_LINES:
            continue
        if _is_compiled(node) and _has_reason(node, lines):
            continue
        found.append(f"{name}:{node.lineno} {node.name}: {length} lines "
                     f"(function, at most {MAX_FUNCTION_LINES})")
    return found


def _function(name, body_lines, decorator="", comment=""):
    body = "".join(f"    x{i} = {i}\n" for i in range(body_lines))
    return f"{comment}{decorator}def {name}():\n{body}"


def test_the_finder_sees_long_modules_and_functions_and_the_reasoned_kernels():
    short = _function("short", 99)               # 100 lines with its def: allowed
    long_plain = _function("long_plain", 100)    # 101 lines
    kernel_no_reason = _function("kernel_no_reason", 150, "@njit(cache=True)\n")
    kernel_reasoned = _function("kernel_reasoned", 150, "@numba.njit\n",
                                "# long: one call per step; splitting costs a call each\n")
    kernel_empty_reason = _function("kernel_empty_reason", 150, "@njit\n", "# long:\n")
    plain_reasoned = _function("plain_reasoned", 150, "", "# long: not compiled\n")
    method = "class C:\n" + "".join(
        "    " + line + "\n" for line in _function("method", 120).splitlines())
    source = "\n".join([short, long_plain, kernel_no_reason, kernel_reasoned,
                        kernel_empty_reason, plain_reasoned, method])
    found = " | ".join(shape_offenders(source, "m.py"))
    for name in ("long_plain", "kernel_no_reason", "kernel_empty_reason",
                 "plain_reasoned", "method"):
        assert f" {name}: " in found, name
    for name in ("short", "kernel_reasoned"):
        assert f" {name}: " not in found, name
    assert "(module" in found                    # 800-odd lines in all
    assert shape_offenders(short, "m.py") == []
    assert shape_offenders("x = 1\n" * MAX_MODULE_LINES, "m.py") == []
    assert shape_offenders("x = 1\n" * (MAX_MODULE_LINES + 1), "m.py") != []


def test_no_long_module_and_no_long_function_outside_reasoned_kernels():
    found = []
    for path in sorted(PKG.rglob("*.py")):
        found += shape_offenders(path.read_text(), str(path.relative_to(PKG)))
    assert not found, "\n".join(["too long:"] + found)
