"""The native back end of the paper's problems: ``multicopter.problems`` asked of the native FMU's chain on whole
arrays, one C call per question (``fmu_src/batch/batch.c``, built by ``fmu_build.batch``).

:class:`NativeModel` answers as :class:`multicopter.problems.Model` does (the same values in, the same outputs by
name out) and evaluates what the native FMU evaluates, element by element, with no Python per element: the same
numbers as the FMU to the last bit (tests/test_batch.py: the native FMU, this back end and the Python model over the
paper's vehicles and random designs). Bands take it where the hover is flown to the reserve (the discharge curve), a
loop over time that the Python model takes a numpy call per step for; sweeps and other bands stay on the Python model
unless asked (``--backend native``): each element of a batch is a vehicle of its own, whose derived constants (the
air density, eq. (6)'s coefficients, the powers of the diameter) cost scalar libm calls here, where numpy's loops
over the whole batch use the CPU's vector units (``faster_backend``; ``make bench`` measures both).
"""
import ctypes
import functools
import math

import numpy as np

from multicopter import interface

PARAMETERS = tuple(v.name for v in interface.PARAMETERS)
INPUTS = tuple(v.name for v in interface.INPUTS)
OUTPUTS = tuple(v.name for v in interface.OUTPUTS)
BOOLEAN = frozenset(v.name for v in interface.OUTPUTS if v.type == "Boolean")
# What a sweep or a band runs on: problems.Model, or this module's (faster_backend: which is the faster for a vehicle).
BACKENDS = ("python", "native")
DESCRIBED = {"python": "the vectorised Python model", "native": "the native batch"}  # each back end, in words

_DOUBLES = ctypes.POINTER(ctypes.c_double)


@functools.cache
def library():
    """The batch library of this checkout's sources, built where it is not yet (``fmu_build.batch``), loaded once
    per process; its table checked against interface.py's."""
    from fmu_build import batch

    lib = ctypes.CDLL(str(batch.build()))
    lib.batch_name.restype = ctypes.c_char_p
    lib.batch_name.argtypes = [ctypes.c_int]
    size, columns, flags = ctypes.c_size_t, ctypes.POINTER(_DOUBLES), ctypes.POINTER(ctypes.c_ubyte)
    lib.batch_start.restype = None
    lib.batch_start.argtypes = [size, size, columns, flags, columns, flags, columns]
    lib.batch_hover_to_reserve.restype = None
    lib.batch_hover_to_reserve.argtypes = [size, size, columns, flags, columns, flags, ctypes.c_double, _DOUBLES]
    names = tuple(lib.batch_name(k).decode() for k in range(len(PARAMETERS) + len(INPUTS) + len(OUTPUTS)))
    if names != PARAMETERS + INPUTS + OUTPUTS:
        raise RuntimeError("the native batch library's variables are not interface.py's: rebuild it")
    return lib


def _pointers(arrays):
    return (_DOUBLES * len(arrays))(*(a.ctypes.data_as(_DOUBLES) for a in arrays))


class _Layout:
    """The elements of one question as the library takes them: the broadcast shape's axes along which some parameter
    varies first (the groups: one vehicle each), the rest after (the elements of a group); each column one value or
    one per group (parameters) or element (inputs), contiguous."""

    def __init__(self, values, inputs):
        params = [np.asarray(values[n], dtype=float) for n in PARAMETERS]
        ins = [np.asarray(inputs[n], dtype=float) for n in INPUTS]
        self.shape = np.broadcast_shapes(*(a.shape for a in params), *(a.shape for a in ins))
        nd = len(self.shape)

        def varies(a, axis):
            return self.shape[axis] > 1 and ((1,) * (nd - a.ndim) + a.shape)[axis] > 1

        groups = [axis for axis in range(nd) if any(varies(a, axis) for a in params)]
        self.order = groups + [axis for axis in range(nd) if axis not in groups]
        self.outer = math.prod(self.shape[axis] for axis in groups)
        self.inner = math.prod(self.shape) // max(self.outer, 1) if self.outer else 0
        first = (Ellipsis,) + (0,) * (nd - len(groups))  # a parameter's value in each group
        self.params = [a.reshape(1) if a.size == 1 else
                       np.ascontiguousarray(np.broadcast_to(a, self.shape).transpose(self.order)[first]).ravel()
                       for a in params]
        self.inputs = [a.reshape(1) if a.size == 1 else
                       np.ascontiguousarray(np.broadcast_to(a, self.shape).transpose(self.order)).ravel() for a in ins]

    def arguments(self):
        flags = (ctypes.c_ubyte * len(self.params))(*(a.size > 1 for a in self.params))
        input_flags = (ctypes.c_ubyte * len(self.inputs))(*(a.size > 1 for a in self.inputs))
        return (self.outer, self.inner, _pointers(self.params), flags, _pointers(self.inputs), input_flags)

    def shaped(self, flat):
        """A result column, from the library's order to the broadcast shape."""
        x = flat.reshape([self.shape[axis] for axis in self.order]).transpose(np.argsort(self.order))
        return x if x.ndim else x[()]


class NativeModel:
    """The native back end: the problems' vehicle(s) on the native FMU's chain, many at once.

    Parameters
    ----------
    values : dict
        FMU parameter values by name, in the FMU's units; a parameter left out takes its start value. Arrays give one
        vehicle per element (broadcast together with the inputs).

    Notes
    -----
    Like ``problems.Model`` it evaluates any values it is given, unchecked (the FMU refuses bad parameters at its
    initialization; here a value the chain cannot evaluate comes out NaN).
    """

    def __init__(self, values):
        self.values = {v.name: v.start for v in interface.PARAMETERS} | dict(values)
        self.lib = library()

    def parameter(self, name):
        return self.values[name]

    def start(self, settings, inputs, names=None):
        """Every FMU output (or those in ``names``) at the start of a flight, by name, in the FMU's units."""
        unknown = set(names or ()) - set(OUTPUTS)
        if unknown:
            raise KeyError(f"no FMU output {', '.join(sorted(unknown))}")
        layout = _Layout({**self.values, **settings}, inputs)
        size = layout.outer * layout.inner
        wanted = {n: np.empty(size) for n in (OUTPUTS if names is None else names)}
        columns = (_DOUBLES * len(OUTPUTS))(*(wanted[n].ctypes.data_as(_DOUBLES) if n in wanted else None
                                              for n in OUTPUTS))
        self.lib.batch_start(*layout.arguments(), columns)
        return {n: layout.shaped(x.astype(bool) if n in BOOLEAN else x) for n, x in wanted.items()}

    def hover_to_reserve(self, settings, inputs, step):
        """As ``problems.Model.hover_to_reserve``: the time to the reserve [min], flown at steps of ``step`` [s]."""
        layout = _Layout({**self.values, **settings}, inputs)
        minutes = np.empty(layout.outer * layout.inner)
        self.lib.batch_hover_to_reserve(*layout.arguments(), float(step), minutes.ctypes.data_as(_DOUBLES))
        result = layout.shaped(minutes)
        return float(result) if np.ndim(result) == 0 else result


def faster_backend(values):
    """The back end that answers the problems of these parameter values the faster (``make bench``, docs/development.md
    "The native batch back end"): the native chain where the hover is flown to the reserve (the discharge curve: a
    loop over time, in C rather than a numpy call per step), else the vectorised Python model (each element a vehicle
    of its own, where numpy's loops use the CPU's vector units and the C chain scalar libm calls)."""
    return "native" if np.any(np.asarray(values.get("battery.discharge_curve", False))) else "python"


def backend(name, values):
    """The problems' back end of that name (BACKENDS) on these parameter values."""
    from multicopter import problems

    if name == "native":
        return NativeModel(values)
    if name == "python":
        return problems.Model(values)
    raise ValueError(f"backend {name!r}: allowed {', '.join(BACKENDS)}")
