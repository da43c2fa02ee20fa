"""Lists and tuples of real numbers read in compiled code: the vectors of a call given as Python
sequences (``solver.solve(v.tolist(), ...)``) packed into one float64 array for the entry
kernels (:mod:`._entry`, bit ``PACKED``), at about 10 ns a number.

NumPy's conversion of the same 35 numbers (``np.array``, which must find their common dtype to
refuse complex ones) costs more than half a whole solve. :func:`pack` instead reads the
sequences through CPython's C API: numba hands the kernel each argument as the object itself
(:data:`PY_OBJECT`, an opaque pointer; no reference is taken, the caller's frame holds one), and
the kernel accepts only what it can convert without running Python code and without losing
information -- exact lists and tuples whose items are ``float`` (or a subclass of it, such as
``np.float64``: ``PyFloat_AsDouble`` reads its stored value), ``int`` or ``bool``. Anything
else (numpy integer or complex scalars, Python complex, strings, nested sequences, an int
beyond float range, sequences of unequal lengths) makes it return -1, and the caller converts
each vector the readable way (``np.asarray``), with the messages that name the argument. So a
numpy complex scalar, whose ``float()`` would drop the imaginary part with only a warning,
never reaches a float conversion here.

The kernel holds the GIL (it is not ``nogil``) and is called only through its entry point with
the signature of :func:`signatures` (numba cannot type a Python object for a dispatch).
"""

from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import NativeValue, intrinsic, models, register_model, unbox

from ._entry import LENGTH_SHIFT, PACKED

__all__ = ["PY_OBJECT", "pack", "signatures"]


class _PyObjectType(types.Opaque):
    """A Python object passed through as its ``PyObject *`` (borrowed)."""

    def __init__(self):
        super().__init__(name="PyObjectRef")


PY_OBJECT = _PyObjectType()
register_model(_PyObjectType)(models.OpaqueModel)


@unbox(_PyObjectType)
def _unbox_object(typ, obj, c):
    return NativeValue(obj)


def _type_global(builder, name):
    """The address of CPython's exported type object ``name`` (``PyFloat_Type``, ...), linked
    in each process (never a number baked into the cached code)."""
    g = builder.module.globals.get(name)
    if g is None:
        g = ir.GlobalVariable(builder.module, ir.IntType(8), name=name)
        g.linkage = "external"
    return g


def _exact_type(name):
    """An intrinsic ``(obj) -> bool``: ``type(obj)`` is CPython's ``name``."""

    @intrinsic
    def is_type(typingctx, obj):
        def codegen(context, builder, signature, args):
            t = context.get_python_api(builder).get_type(args[0])
            g = _type_global(builder, name)
            return builder.icmp_unsigned("==", builder.bitcast(t, g.type), g)
        return types.boolean(PY_OBJECT), codegen
    return is_type


_is_list, _is_tuple = _exact_type("PyList_Type"), _exact_type("PyTuple_Type")
_is_exact_float, _is_int, _is_bool = (_exact_type(n) for n in ("PyFloat_Type", "PyLong_Type",
                                                                "PyBool_Type"))


@intrinsic
def _is_float_subclass(typingctx, obj):
    """``isinstance(obj, float)`` for a type that is not float itself (``PyType_IsSubtype``)."""
    def codegen(context, builder, signature, args):
        pyapi = context.get_python_api(builder)
        t = pyapi.get_type(args[0])
        fn = pyapi._get_function(ir.FunctionType(ir.IntType(32), [pyapi.pyobj, pyapi.pyobj]),
                                 name="PyType_IsSubtype")
        g = builder.bitcast(_type_global(builder, "PyFloat_Type"), pyapi.pyobj)
        return builder.icmp_signed("!=", builder.call(fn, [t, g]), ir.Constant(ir.IntType(32), 0))
    return types.boolean(PY_OBJECT), codegen


@intrinsic
def _is_none(typingctx, obj):
    def codegen(context, builder, signature, args):
        return builder.icmp_unsigned("==", args[0], context.get_python_api(builder).borrow_none())
    return types.boolean(PY_OBJECT), codegen


def _c_function(name, result, *params):
    """An intrinsic calling the C-API function ``name``; ``result`` and ``params`` are numba
    types among PY_OBJECT, intp and float64."""

    def llvm(pyapi, t):
        return pyapi.pyobj if t is PY_OBJECT else (
            pyapi.py_ssize_t if t is types.intp else ir.DoubleType())

    def codegen(context, builder, signature, values):
        pyapi = context.get_python_api(builder)
        fnty = ir.FunctionType(llvm(pyapi, result), [llvm(pyapi, p) for p in params])
        return builder.call(pyapi._get_function(fnty, name=name), list(values))

    if len(params) == 1:
        @intrinsic
        def call(typingctx, a):
            return result(*params), codegen
    else:
        @intrinsic
        def call(typingctx, a, b):
            return result(*params), codegen
    return call


_list_size = _c_function("PyList_Size", types.intp, PY_OBJECT)
_tuple_size = _c_function("PyTuple_Size", types.intp, PY_OBJECT)
_list_item = _c_function("PyList_GetItem", PY_OBJECT, PY_OBJECT, types.intp)  # (borrowed)
_tuple_item = _c_function("PyTuple_GetItem", PY_OBJECT, PY_OBJECT, types.intp)
_as_double = _c_function("PyFloat_AsDouble", types.float64, PY_OBJECT)


@intrinsic
def _clear_error(typingctx):
    """True after clearing a pending Python exception; False when there is none."""
    def codegen(context, builder, signature, args):
        pyapi = context.get_python_api(builder)
        pending = cgutils.is_not_null(builder, pyapi.err_occurred())
        with builder.if_then(pending):
            pyapi.err_clear()
        return pending
    return types.boolean(), codegen


@njit(cache=True, inline="always", _nrt=False)
def _length(obj):
    """len(obj) of an exact list or tuple; -1 for anything else."""
    if _is_list(obj):
        return _list_size(obj)
    if _is_tuple(obj):
        return _tuple_size(obj)
    return -1


@njit(cache=True, inline="always", _nrt=False)
def _copy(obj, n, out, at):
    """out[at:at + n] = the n items of the list or tuple obj; False on an item that is not a
    float, int or bool, or an int beyond float range (out is then partly written)."""
    in_list = _is_list(obj)
    for i in range(n):
        item = _list_item(obj, i) if in_list else _tuple_item(obj, i)
        if not (_is_exact_float(item) or _is_int(item) or _is_bool(item)
                or _is_float_subclass(item)):
            return False
        x = _as_double(item)
        if x == -1.0 and _clear_error():  # (OverflowError of a huge int)
            return False
        out[at + i] = x
    return True


@njit(cache=True, _nrt=False)
def pack(v, umin, umax, u0, W0, out):
    """Write v, umin, umax, then u0 and W0 when they are not None, into ``out`` (float64, of
    exactly their total length), each a list or tuple of real numbers, umin, umax, u0 and W0 of
    one length: returns the ``start`` of :func:`._entry.solve` for them (``PACKED``, len(v) above
    ``LENGTH_SHIFT``, the bits of u0 and a float W0), or -1 when one of them is not such a
    sequence, the lengths differ or do not add up to ``out.size`` (then convert them one by
    one)."""
    k, m = _length(v), _length(umin)
    if k < 0 or m < 0 or _length(umax) != m:
        return -1
    start, n = PACKED + (k << LENGTH_SHIFT), k + 2 * m
    has_u0, has_W0 = not _is_none(u0), not _is_none(W0)
    if has_u0:
        if _length(u0) != m:
            return -1
        start, n = start + 1, n + m
    if has_W0:
        if _length(W0) != m:
            return -1
        start, n = start + 6, n + m  # (bits 1 and 2: a W0, given as floats)
    if n != out.size:
        return -1
    if not (_copy(v, k, out, 0) and _copy(umin, m, out, k) and _copy(umax, m, out, k + m)):
        return -1
    if has_u0 and not _copy(u0, m, out, k + 2 * m):
        return -1
    if has_W0 and not _copy(W0, m, out, n - m):
        return -1
    return start


def signatures():
    """``{pack: [argument types]}``: five objects and the float64 output."""
    return {pack: [(PY_OBJECT,) * 5 + (types.float64[::1],)]}
