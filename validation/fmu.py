"""A thin fmpy driver for the propulsion FMU: set parameters and inputs by name, read outputs, fly.

``PropulsionFmu.fly`` flies the FMU over time at inputs that change between steps (missions, Problem 1 with the discharge
curve); ``make bench`` keeps its own bare loop, which is what it measures.

One piece: the driver every FMU run of the harness goes through, its instance and the callbacks it needs.
"""
import functools
import itertools
import os
import shutil
import sys
from pathlib import Path

from ctypes import byref

from fmpy import extract, read_model_description
from fmpy.fmi1 import calloc, free
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy.logging import addLoggerProxy

from multicopter.constants import MAH

STATUS = ("OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING")

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_FMU = ROOT / "build" / "MulticopterPropulsion.fmu"
DEFAULT_NATIVE = ROOT / "build" / "native" / "MulticopterPropulsion.fmu"


def leave(status):
    """End a process that may have run the pythonfmu FMU: flush, then exit without the exit handlers.

    pythonfmu 0.7's library destructor reads memory the exit handlers have already freed (valgrind:
    finalizePythonInterpreter) and, the more of its instances a process made, the likelier it aborts the
    process at exit ("corrupted double-linked list"), after all its work is done; tests/host/fmi2_run.c
    leaves the same way. Every command's process ends here; in-process callers (the tests) use ``main``.
    """
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)


# fmpy's logger proxy (fmpy.logging.addLoggerProxy, which formats an FMI 2 message's variadic arguments) keeps one
# logger for the whole process, the last one it was given: every instance's messages go there, and a logger freed
# since (one that fmpy.simulate_fmu made for its run) crashes the process at the next message. So one logger lives
# as long as the process and hands each message on by its componentEnvironment, a number per instance; a message of
# an instance it does not know (fmpy's default callbacks) is printed, as fmpy's own logger does.
_LOGS = {}  # componentEnvironment -> log(status, text) of a live instance
_ENVIRONMENTS = itertools.count(1)


def _dispatch(environment, instance, status, category, message):
    text = message.decode(errors="replace") if isinstance(message, bytes) else str(message)
    log = _LOGS.get(environment)
    if log is None:
        print(f"[{STATUS[status] if 0 <= status < len(STATUS) else status}] {text}")
    else:
        log(status, text)


_DISPATCH = fmi2CallbackLoggerTYPE(_dispatch)


def claim_logger_proxy():
    """Make fmpy's logger proxy hand every FMI 2 message to ``_dispatch`` again (after fmpy.simulate_fmu gave it a
    logger of its own, freed when it returned)."""
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = _DISPATCH
    addLoggerProxy(byref(callbacks))  # it takes the logger of a struct whose logger is not its own proxy yet


def fmi2_callbacks(log):
    """The FMI 2 callbacks of one instance, whose messages reach ``log(status, text)``; ``release_callbacks`` when
    the instance is freed. Keep the result as long as the instance lives: ctypes must not free it."""
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = _DISPATCH
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    callbacks.componentEnvironment = next(_ENVIRONMENTS)
    _LOGS[callbacks.componentEnvironment] = log
    addLoggerProxy(byref(callbacks))
    return callbacks


def release_callbacks(callbacks):
    _LOGS.pop(callbacks.componentEnvironment, None)


def input_signals(fmu, signals):
    """``signals`` (a structured array: time, then some of the FMU's inputs, as fmpy's ``simulate_fmu`` takes them)
    with every other input of ``fmu`` held at its start value: fmpy warns of each input the array lacks ("missing
    input for variable"), though it holds them at their start values all the same."""
    import numpy as np

    def kind(v):  # FMI 2's Real, Integer, Boolean; FMI 3's Float64, Int32, ...
        return np.bool_ if v.type == "Boolean" else float if v.type in ("Real", "Float64", "Float32") else np.int64

    missing = [v for v in read_model_description(str(fmu), validate=False).modelVariables
               if v.causality == "input" and v.name not in signals.dtype.names]
    full = np.zeros(signals.shape, dtype=signals.dtype.descr + [(v.name, kind(v)) for v in missing])
    for name in signals.dtype.names:
        full[name] = signals[name]
    for v in missing:
        full[v.name] = str(v.start).lower() in ("true", "1") if v.type == "Boolean" else kind(v)(float(v.start))
    return full


class FmuError(RuntimeError):
    """An FMI call failed; ``messages`` holds what the FMU logged, ``status`` the FMI status (3 if none)."""

    def __init__(self, message, messages=(), status=3):
        super().__init__(message + ("".join(f"\n  {m}" for m in messages)))
        self.messages = list(messages)
        self.status = status


# The make target that builds each FMU of build/ (the Makefile's), for the message of a command that finds none.
BUILT_BY = {DEFAULT_FMU: "make fmu", DEFAULT_NATIVE: "make native",
            ROOT / "build" / "fmi3" / "MulticopterPropulsion.fmu": "make fmi3",
            ROOT / "build" / "native" / "MulticopterRotors.fmu": "make rotors",
            ROOT / "build" / "fmi3" / "MulticopterRotors.fmu": "make rotors"}
DRIVEN = ("build/native/MulticopterPropulsion.fmu (`make native`) or build/MulticopterPropulsion.fmu (`make fmu`)")


def _model_description(path):
    """The FMU's modelDescription, read once per FMU file as it is (a campaign opens one instance per recording)."""
    stat = os.stat(path)
    return _read_description(str(path), stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=16)
def _read_description(path, mtime_ns, size):
    return read_model_description(path)


def shown_path(path):
    """A path as a user reads it: relative to the project where it is inside it, e.g. build/MulticopterPropulsion.fmu."""
    path = Path(path)
    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def missing_fmu(path):
    """The message for an FMU that is not there: the make target that builds it, or the FMUs a command drives."""
    target = BUILT_BY.get(Path(path).resolve())
    return (f"no FMU at {shown_path(path)}: " + (f"build it with `{target}`" if target else
                                                  f"give --fmu an FMU that exists, e.g. {DRIVEN}"))


def model_name(path):
    """The modelName of the FMU at ``path``, or the file's stem where it cannot be read."""
    try:
        return read_model_description(str(path), validate=False).modelName
    except Exception:  # not there, or not an FMU: its name is all there is
        return Path(path).stem


def check_fmu2(path, model="MulticopterPropulsion"):
    """FmuError unless ``path`` is an FMI 2.0 FMU with Co-Simulation (what PropulsionFmu drives) of ``model`` (None:
    any), naming what it is and what the command needs."""
    import zipfile

    path = Path(path)
    if not zipfile.is_zipfile(path):
        raise FmuError(f"--fmu {path}: not an FMU (an FMU is a zip archive); this command drives {DRIVEN}")
    try:
        md = read_model_description(str(path), validate=False)
    except Exception as exc:  # a zip without a readable modelDescription.xml
        raise FmuError(f"--fmu {path}: not an FMU: {exc}") from None
    if md.fmiVersion != "2.0" or md.coSimulation is None:
        what = f"an FMI {md.fmiVersion} FMU" + ("" if md.coSimulation else " without Co-Simulation")
        raise FmuError(f"--fmu {path}: {what}: this command drives an FMI 2.0 Co-Simulation FMU, {DRIVEN} (FMI 3.0 "
                       f"hosts take build/fmi3/, docs/hosts.md)")
    if model is not None and md.modelName != model:
        raise FmuError(f"--fmu {path} is {md.modelName}: this command drives {model}, {DRIVEN}")


class PropulsionFmu:
    """One instance of an FMI 2.0 Co-Simulation FMU (the propulsion FMU, or any other: the closed loop's), parameters
    applied and initialized.

    Parameters
    ----------
    parameters : dict
        FMU parameter and input start values by variable name, in the units
        the FMU declares.
    fmu : path, optional
        The FMU file.
    unzipdir : path, optional
        An extraction of ``fmu`` to use (and keep) instead of extracting it anew.
    refuse_logged_errors : bool, optional
        Raise FmuError when the FMU logs an error during exitInitializationMode
        (pythonfmu's way of refusing parameters); False keeps the instance, to
        see what the FMU answers next.
    """

    def __init__(self, parameters=None, fmu=DEFAULT_FMU, instance_name="propulsion", unzipdir=None,
                 refuse_logged_errors=True):
        self.fmu_path = Path(fmu)
        self.model_description = _model_description(self.fmu_path)
        self.variables = {v.name: v for v in self.model_description.modelVariables}
        self.messages = []
        self._own_unzipdir = unzipdir is None
        self._unzipdir = extract(str(self.fmu_path)) if unzipdir is None else str(unzipdir)
        self.instance_name = instance_name
        self._fmu = FMU2Slave(guid=self.model_description.guid, unzipDirectory=self._unzipdir,
                              modelIdentifier=self.model_description.coSimulation.modelIdentifier,
                              instanceName=instance_name)
        self._callbacks = fmi2_callbacks(self._log)  # kept on self while the FMU lives
        self._fmu.instantiate(loggingOn=True, callbacks=self._callbacks)
        self.time = 0.0
        try:
            self._call("setupExperiment", self._fmu.setupExperiment, startTime=0.0)
            self._call("enterInitializationMode", self._fmu.enterInitializationMode)
            self.set(**(parameters or {}))
            start = len(self.messages)
            self._call("exitInitializationMode", self._fmu.exitInitializationMode)
            errors = [m for m in self.messages[start:] if m.startswith(("[ERROR]", "[FATAL]"))]
            if errors and refuse_logged_errors:  # pythonfmu cannot return fmi2Error; the FMU logs it instead
                raise FmuError("exitInitializationMode: the FMU refused its parameters", errors)
        except Exception:  # a refusal, or a value no FMU variable takes: the instance goes with it
            self.close()
            raise
        self.outputs = tuple(v.name for v in self.model_description.modelVariables if v.causality == "output")
        self._getters = {"Real": self._fmu.getReal, "Integer": self._fmu.getInteger,
                         "Boolean": self._fmu.getBoolean}
        self._get_plans = {}

    def _log(self, status, text):
        self.messages.append(f"[{STATUS[status] if 0 <= status < len(STATUS) else status}] {text}")

    def _call(self, name, function, *args, **kwargs):
        start = len(self.messages)
        try:
            return function(*args, **kwargs)
        except Exception as exc:  # fmpy raises on any status above warning
            raise FmuError(f"{name} failed: {exc}", self.messages[start:], getattr(exc, "status", 3)) from None

    def set(self, **values):
        """Set variables by name: ``set(**{"weight": 14.7, "trim": True})``."""
        for name, value in values.items():
            if name not in self.variables:
                raise KeyError(f"the FMU has no variable {name!r}")
            var = self.variables[name]
            vr = [var.valueReference]
            if var.type == "Real":
                self._call(f"setReal({name})", self._fmu.setReal, vr, [float(value)])
            elif var.type == "Integer":
                if float(value) != int(value):  # never truncated: 6.9 rotors are no 6
                    raise ValueError(f"{name} = {value!r}: a whole number is required")
                self._call(f"setInteger({name})", self._fmu.setInteger, vr, [int(value)])
            elif var.type == "Boolean":
                self._call(f"setBoolean({name})", self._fmu.setBoolean, vr, [bool(value)])
            else:
                raise TypeError(f"{name}: unsupported type {var.type}")

    def get(self, names=None):
        """Variables by name, as a dict (all outputs when ``names`` is None)."""
        names = self.outputs if names is None else tuple(names)
        plan = self._get_plans.get(names)
        if plan is None:
            plan = self._get_plans[names] = self._get_plan(names)
        result = {}
        for kind, group, vrs in plan:
            result.update(zip(group, self._call("get" + kind, self._getters[kind], vrs)))
        return result if len(plan) == 1 else {n: result[n] for n in names}

    def _get_plan(self, names):
        """(type, names, value references) per type: one FMI call each."""
        by_type = {}
        for n in names:
            if n not in self.variables:
                raise KeyError(f"the FMU has no variable {n!r}")
            by_type.setdefault(self.variables[n].type, []).append(n)
        return [(kind, group, [self.variables[n].valueReference for n in group]) for kind, group in by_type.items()]

    def step(self, step_size, at=None):
        """Advance by ``step_size`` seconds, from the communication point ``at`` (default: where the last step
        ended); raises FmuError on discard (e.g. an empty battery)."""
        self.time = self.time if at is None else at
        self._call(f"doStep(t={self.time:g})", self._fmu.doStep, currentCommunicationPoint=self.time,
                   communicationStepSize=step_size)
        self.time += step_size

    def fly(self, duration, step, until=None, between=None):
        """Fly the FMU at its present inputs for ``duration`` seconds, in steps of ``step`` (the last shorter).

        Parameters
        ----------
        duration : float
            How long; math.inf: until ``until`` or an empty battery. [s]
        step : float
            Communication step size. [s]
        until : callable, optional
            record -> bool: stop before the next step where it is true (it sees the record at the start too).
        between : callable, optional
            seconds -> None, called after each step before its record (an input that moves with the flight,
            e.g. the altitude of a climb).

        Returns
        -------
        (list of dict, bool)
            Every output with the ``time``: the record at the start, then one after each step; and whether
            the battery emptied, which stops the flight: the FMU stops that step where the charge runs out
            ([1] eq. (22) at the step's current), and the last record is at that time.
        """
        records = [{"time": self.time, **self.get()}]
        left = duration
        while left > 1e-12 and not (until and until(records[-1])):
            h = min(step, left)
            before = records[-1]
            try:
                self.step(h)
            except FmuError as exc:
                if "battery empty" not in str(exc):
                    raise
                self.time = before["time"] + before["remaining_capacity"] * MAH / before["battery_current"]
                records.append({"time": self.time, **self.get()})
                return records, True
            left -= h
            if between:
                between(h)
            records.append({"time": self.time, **self.get()})
        return records, False

    def replay(self, time, inputs, outputs):
        """Drive the FMU over a recorded time line: the inputs of each row, its outputs, then a step to the next row.

        Parameters
        ----------
        time : array_like
            The rows' times, rising. [s]
        inputs : dict
            FMU input name -> one value per row.
        outputs : sequence of str
            The outputs to record.

        Returns
        -------
        dict
            Output name -> array, one value per row: the operating point at that row's inputs (the FMU evaluates
            on a get after a set), the flight state integrated up to it.

        Notes
        -----
        Beside ``fly``, which steps at inputs a caller changes now and then: here the inputs change at every step,
        taken from a log, and each type's inputs go in one FMI call per row (a flight log has thousands of rows).
        The rows go straight from arrays to the FMU's own fmi2SetReal, fmi2SetBoolean, fmi2GetReal and fmi2DoStep
        (ctypes, each status checked here), not through fmpy's per-call wrappers, which build ctypes arrays of every
        value at every call.
        """
        import ctypes

        import numpy as np

        time = np.asarray(time, dtype=float)
        rows = len(time)
        dll, component = self._fmu.dll, self._fmu.component
        names = {kind: [n for n in inputs if self.variables[n].type == kind] for kind in ("Real", "Boolean")}
        recorded = np.empty((rows, len(outputs)))
        calls = [(f"set{kind}", f"fmi2Set{kind}", names[kind], np.ascontiguousarray(np.column_stack(
            [np.asarray(inputs[n]).astype(dtype) for n in names[kind]]).reshape(rows, -1)), ctype)
            for kind, dtype, ctype in (("Real", float, ctypes.c_double), ("Boolean", np.int32, ctypes.c_int))
            if names[kind]]
        calls.append(("getReal", "fmi2GetReal", outputs, recorded, ctypes.c_double))
        plans = []  # (label, FMI function, value references, their count, the row pointer, its address, row 0, bytes)
        for label, function, group, values, ctype in calls:
            vrs = (ctypes.c_uint * len(group))(*(self.variables[n].valueReference for n in group))
            pointer = ctypes.POINTER(ctype)()
            plans.append((label, function, getattr(dll, function), vrs, len(group), pointer,
                          ctypes.c_void_p.from_buffer(pointer), values.ctypes.data, values.strides[0]))
        do_step = dll.fmi2DoStep

        def failed(status, label, function, start):  # above fmi2Warning, where fmpy's own wrappers raise
            said = STATUS[status].lower() if 0 <= status < len(STATUS) else status
            return FmuError(f"{label} failed: {function} failed with status {status} ({said}).", self.messages[start:],
                            status)

        for k in range(rows):
            start = len(self.messages)
            for label, function, call, vrs, n, pointer, address, first, stride in plans:
                address.value = first + k * stride  # the pointer at row k
                status = call(component, vrs, n, pointer)
                if status > 1:
                    raise failed(status, f"{label}(row {k})", function, start)
            if k + 1 < rows:
                step = time[k + 1] - time[k]
                status = do_step(component, self.time, step, 1)
                if status > 1:
                    raise failed(status, f"doStep(t={self.time:g})", "fmi2DoStep", start)
                self.time += step
        return {n: recorded[:, j] for j, n in enumerate(outputs)}

    def save_state(self):
        """The FMU's state and the time (fmi2GetFMUstate); free it with free_state."""
        return self._call("getFMUstate", self._fmu.getFMUstate), self.time

    def restore_state(self, saved):
        """Go back to a state from save_state or deserialize_state (fmi2SetFMUstate)."""
        state, self.time = saved
        self._call("setFMUstate", self._fmu.setFMUstate, state)

    def free_state(self, saved):
        self._call("freeFMUstate", self._fmu.freeFMUstate, saved[0])

    def serialize_state(self, saved):
        """(bytes, time) of a saved state (fmi2SerializeFMUstate)."""
        return self._call("serializeFMUstate", self._fmu.serializeFMUstate, saved[0]), saved[1]

    def deserialize_state(self, serialized):
        """A saved state from serialize_state's (bytes, time), for restore_state."""
        data, time = serialized
        return self._call("deSerializeFMUstate", self._fmu.deSerializeFMUstate, data), time

    def close(self):
        """Terminate and free the instance and its extracted files."""
        if self._fmu is not None:
            try:
                self._fmu.terminate()
            except Exception:
                pass
            self._fmu.freeInstance()
            self._fmu = None
            release_callbacks(self._callbacks)
        if self._own_unzipdir:
            shutil.rmtree(self._unzipdir, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

