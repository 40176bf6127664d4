"""FMI 2.0 co-simulation adapter over the flight model (``multicopter.flight``).

FMI glue only: the variables of ``interface.py``, their values, one flight
state, and the rules of when to evaluate. Problems reach the host through the
FMU logger and FMI status codes, never as a Python exception: in pythonfmu 0.7
an exception becomes fmi2Fatal and its clean-up frees the instance twice,
which aborts the host process. So bad parameters are logged at fmi2Error
level during exitInitializationMode (which pythonfmu can only answer with
fmi2OK) and every later ``doStep`` is refused with fmi2Discard (logged at
Error, as the native FMU's fmi2Error); bad inputs and an empty battery make
``doStep`` return fmi2Discard too, logged at Discard as in the native FMU.
The words are ``messages.py``'s, which the native FMU prints too.
"""
import functools
import importlib
import math

from pythonfmu import Boolean, DefaultExperiment, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Status

# The build replaces this name with the bundled package's versioned name, so
# that two different builds loaded into one interpreter never share modules.
MODEL_PACKAGE = "multicopter"
flight = importlib.import_module(MODEL_PACKAGE + ".flight")
interface = importlib.import_module(MODEL_PACKAGE + ".interface")
messages = importlib.import_module(MODEL_PACKAGE + ".messages")

_TYPES = {"Real": Real, "Integer": Integer, "Boolean": Boolean}


class _Outputs(dict):
    """The outputs at the present values and state: filled by ``fill`` on the first look-up after a clear.

    Each output's getter is this dict's own ``__getitem__`` with its name (no Python frame per output), the
    cost the host pays for every output of every step."""

    def __init__(self, fill):
        super().__init__()
        self.fill = fill

    def __missing__(self, name):
        fresh = self.fill()
        self.update(fresh)
        return fresh[name]
_ZERO_OUTPUTS = {v.name: (0.0 if v.type == "Real" else False) for v in interface.OUTPUTS}
_REALS = {v.name for v in interface.OUTPUTS if v.type == "Real"}


def _guarded(fallback):
    """Catch every exception of an FMI entry point: log it, refuse further steps, return ``fallback``.

    A Python exception reaching pythonfmu becomes fmi2Fatal and can abort the host.
    """
    def wrap(method):
        @functools.wraps(method)
        def safe(self, *args):
            try:
                return method(self, *args)
            except Exception as exc:  # noqa: BLE001 -- the host must never see it
                error = f"internal error in {method.__name__.strip('_')}: {type(exc).__name__}: {exc}"
                self.refusal = f"after an {error}"
                self.log(error, Fmi2Status.error)
                return fallback() if callable(fallback) else fallback
        return safe
    return wrap


class MulticopterPropulsion(Fmi2Slave):
    author = interface.AUTHOR
    description = interface.DESCRIPTION
    version = importlib.import_module(MODEL_PACKAGE).__version__
    default_experiment = DefaultExperiment(**interface.DEFAULT_EXPERIMENT)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.values = {v.name: v.start for v in interface.PARAMETERS + interface.INPUTS}
        self.state = flight.FlightState()
        self.refusal = None  # why every step is refused (parameters bad at initialization, an internal error)
        self._spec = None  # flight.propulsion(values), built once per parameter change
        self._follows_charge = False  # the discharge curve is on: every step changes the operating point
        self._dirty = True  # a value changed since the operating point was evaluated
        self._good = None  # (spec, operating point, its outputs) at the last good values
        self._problems = []  # what is wrong with the present values; the last good point is kept
        self._out = _Outputs(self._fresh_outputs)  # the outputs, until a value changes or a step is taken
        for v in interface.VARIABLES:
            self.register_variable(self._declare(v))

    def _declare(self, v):
        kind = _TYPES[v.type]
        causality = getattr(Fmi2Causality, v.causality)
        variability = getattr(Fmi2Variability, v.variability)
        if v.causality == "output":
            return kind(v.name, causality=causality, variability=variability, description=v.description,
                        getter=functools.partial(self._out.__getitem__, v.name))
        return kind(v.name, causality=causality, variability=variability, description=v.description,
                    getter=lambda n=v.name: self.values[n], setter=lambda x, n=v.name: self._set(n, x))

    @_guarded(None)
    def _set(self, name, value):
        var = interface.BY_NAME[name]
        if var.clamped and value == value:
            clamped = min(max(value, var.low), var.high)
            if clamped != value:
                self.log(messages.CLAMPED.format(name, repr(value), var.unit_suffix, var.allowed(), f"{clamped:g}"),
                         Fmi2Status.warning)
                value = clamped
        self.values[name] = value
        if var.causality == "parameter":
            self._spec = None
        self._dirty = True
        self._out.clear()

    @_guarded(None)
    def exit_initialization_mode(self):
        self._evaluate()
        for p in self._problems:
            self.log(p, Fmi2Status.error)
        if self._problems:
            self.refusal = messages.PARAMETERS_REFUSED + "; ".join(self._problems)
            self._good = None
            return
        self.state = flight.initial_state(self._spec)._replace(saturated=self.state.saturated)

    def _evaluate(self):
        """The operating point at the present values; while they are bad, the last good one and the problems."""
        self._dirty = False
        self._problems = []
        if self._spec is None:
            self._spec, self._problems = flight.checked_propulsion(self.values)
            self._follows_charge = bool(self.values["battery.discharge_curve"])
        self._problems += flight.input_problems(self.values)
        if self._problems:
            return
        v = self.values
        point = flight.operating_point(self._spec, self.state, v)
        problem = flight.point_problem(point, v)
        if problem:
            self._problems = [problem]
            return
        saturated = bool(point.throttle_saturated)
        if saturated and not self.state.saturated:
            self.log(messages.SATURATED.format(f"{v['weight']:g}", f"{v['pitch']:g}", f"{float(point.total_thrust):.4g}"),
                     Fmi2Status.warning)
        self.state = self.state._replace(saturated=saturated)
        self._good = (self._spec, point, self._plain(flight.point_outputs(point)))

    @_guarded(lambda: _ZERO_OUTPUTS)
    def _fresh_outputs(self):
        if self._dirty and self.refusal is None:
            self._evaluate()
        if self._good is None:  # parameters never valid: nothing to report but zeros
            return _ZERO_OUTPUTS
        spec, point, point_outputs = self._good
        out = dict(point_outputs)
        for k, x in flight.state_outputs(spec, self.state, point).items():
            out[k] = float(x) if k in _REALS else bool(x)
        return out

    @staticmethod
    def _plain(outputs):
        """Python floats and bools, as pythonfmu hands them to the host."""
        return {k: (float(x) if isinstance(_ZERO_OUTPUTS[k], float) else bool(x)) for k, x in outputs.items()}

    # -- saved state (fmi2GetFMUstate, fmi2SetFMUstate, serialization as JSON by pythonfmu) --
    @_guarded(dict)
    def _get_fmu_state(self):
        return {"values": dict(self.values), "state": self.state._asdict(), "refusal": self.refusal}

    @_guarded(None)
    def _set_fmu_state(self, saved):
        self.values = dict(saved["values"])
        self.state = flight.FlightState(**saved["state"])
        self.refusal = saved["refusal"]
        self._spec = self._good = None
        self._out.clear()
        self._dirty = True

    @_guarded(False)
    def do_step(self, current_time, step_size):
        self._out.clear()
        if self.refusal:
            self.log(messages.STEP_REFUSED.format(f"{current_time:g}", self.refusal), Fmi2Status.error)
            return False
        if self.state.empty:
            self.log(messages.EMPTY.format(f"{current_time:g}"), Fmi2Status.discard)
            return False
        if self._dirty:
            self._evaluate()
        if self._problems:
            self.log(messages.INPUT_REFUSED.format(f"{current_time:g}", self._problems[0]), Fmi2Status.discard)
            return False
        spec, point, _ = self._good
        self.state, events = flight.advance(spec, self.state, point, step_size, current_time)
        self._dirty = self._follows_charge  # the battery voltage follows the charge: evaluate again
        if events is flight.NOTHING:
            return True
        if not math.isnan(events.empty_at):
            self.log(messages.EMPTIED.format(f"{events.empty_at:.6g}", f"{float(point.battery_current):.4g}"),
                     Fmi2Status.discard)
            return False
        if not math.isnan(events.reserve_at):
            self.log(messages.RESERVE.format(f"{events.reserve_at:.6g}"), Fmi2Status.warning)
        return True
