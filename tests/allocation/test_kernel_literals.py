"""No kernel passes a literal int or bool to a compiled (not inlined) kernel.

numba types a literal argument of a call between kernels as ``Literal[int](-1)`` or
``Literal[bool](False)`` and compiles the callee once more for it, beside its int64 or bool
signature (docs/performance.md, "Compile time"): the MLS iteration's ``-1`` compiled
``_mls_multipliers`` twice (5.7 s of the warmup), the FCS effectiveness loop's ``False`` and the
controller's ``True`` compiled the aerodynamic build-up twice. Constants go to kernels as numpy
scalars (``np.int64(-1)``, ``np.bool_(False)``). This is a scan of the sources, not a compile.
"""

import ast
import importlib

from numba.core.registry import CPUDispatcher

from flightopt import _kernel_cache


def _is_literal(node, module, local):
    """An int or bool constant, its negation, or a module-level Python int or bool by name."""
    if isinstance(node, ast.Constant):
        return isinstance(node.value, (bool, int))
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        return _is_literal(node.operand, module, local)
    if isinstance(node, ast.Name) and node.id not in local:
        return isinstance(getattr(module, node.id, None), (bool, int))
    return False


def _compiled(obj):
    return isinstance(obj, CPUDispatcher) and obj.targetoptions.get("inline", "never") == "never"


def literal_calls(source, module):
    """``(line, kernel, callee, argument)`` of every call inside a kernel of ``module`` (its
    ``source``) that passes a literal to a compiled kernel."""
    found = []
    for fn in ast.walk(ast.parse(source)):
        if not (isinstance(fn, ast.FunctionDef) and isinstance(getattr(module, fn.name, None),
                                                                CPUDispatcher)):
            continue
        local = {a.arg for a in fn.args.args} | {
            n.id for n in ast.walk(fn) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)}
        for call in ast.walk(fn):
            if not (isinstance(call, ast.Call) and isinstance(call.func, ast.Name)
                    and _compiled(getattr(module, call.func.id, None))):
                continue
            for arg in [*call.args, *(k.value for k in call.keywords)]:
                if _is_literal(arg, module, local):
                    found.append((call.lineno, fn.name, call.func.id, ast.unparse(arg)))
    return found


def _modules():
    for path in _kernel_cache.kernel_modules():
        name = path.relative_to(_kernel_cache._ROOT).with_suffix("").as_posix().replace("/", ".")
        yield path, importlib.import_module(f"flightopt.{name}")


def test_no_kernel_passes_a_literal_to_a_compiled_kernel():
    found = {path.name: hits for path, module in _modules()
             if (hits := literal_calls(path.read_text(encoding="utf-8"), module))}
    assert found == {}


def test_the_scan_finds_the_literals_it_is_for():
    """The call that compiled the MLS multipliers twice, and a bool literal and a module-level
    int, are found in the MLS iteration's module; the fixed call (an int64 scalar) is not."""
    from flightopt.allocation.compiled import _active_set

    kernel = '''
def mls_iterations(A, b, target, tolA, fixed, scale, z, W, lam, fw, iw, fine):
    _mls_multipliers(A, b, target, tolA, fixed, scale, z, W, lam, {}, UNKNOWN, fw, iw, fine)
'''
    for arg in ("-1", "True", "UPDATE_MIN"):
        assert [hit[2:] for hit in literal_calls(kernel.format(arg), _active_set)] == [
            ("_mls_multipliers", arg)]
    assert literal_calls(kernel.format("NO_FACTOR"), _active_set) == []
