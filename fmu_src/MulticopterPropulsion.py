"""FMI 2.0 co-simulation adapter over the propulsion-chain model.

A thin layer: it declares the variables of ``interface.py``, converts their
units to SI, calls ``chain.trim_point`` or ``chain.throttle_point``, and
integrates the battery charge and the distance over each step. Problems reach
the host through the FMU logger and FMI status codes, never as a Python
exception: in pythonfmu 0.7 an exception becomes fmi2Fatal and its clean-up
frees the instance twice, which aborts the host process. So bad parameters are
logged at fmi2Error level during exitInitializationMode (which pythonfmu can
only answer with fmi2OK) and every later ``doStep`` is refused with
fmi2Discard; bad inputs and an empty battery make ``doStep`` return
fmi2Discard too, with a message.
"""
import copy
import functools
import importlib
import math

import numpy as np
from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Status

# The build replaces this name with the bundled package's versioned name, so
# that two different builds loaded into one interpreter never share modules.
MODEL_PACKAGE = "multicopter"
chain = importlib.import_module(MODEL_PACKAGE + ".chain")
interface = importlib.import_module(MODEL_PACKAGE + ".interface")

_TYPES = {"Real": Real, "Integer": Integer, "Boolean": Boolean}


def _guarded(fallback):
    """Catch every exception of an FMI entry point: log it, remember it, return ``fallback``.

    A Python exception reaching pythonfmu becomes fmi2Fatal and can abort the
    host; after a caught one the instance refuses to step (fmi2Discard).
    """
    def wrap(method):
        @functools.wraps(method)
        def safe(self, *args):
            try:
                return method(self, *args)
            except Exception as exc:  # noqa: BLE001 -- the host must never see it
                self._fault = f"internal error in {method.__name__.strip('_')}: {type(exc).__name__}: {exc}"
                self.log(self._fault, Fmi2Status.error)
                return fallback() if callable(fallback) else fallback
        return safe
    return wrap
_CLAMPED_INPUTS = ("throttle", "pitch")


class MulticopterPropulsion(Fmi2Slave):
    author = "multicopter-fmu contributors"
    description = ("Propulsion chain of an electric multicopter (propeller, motor, ESC, battery) after "
                   "Shi, Dai, Zhang, Quan, IEEE/ASME Trans. Mechatronics 22(3), 2017")
    version = importlib.import_module(MODEL_PACKAGE).__version__

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.values = {v.name: v.start for v in interface.PARAMETERS + interface.INPUTS}
        self.used_charge = 0.0  # [C]
        self.distance = 0.0  # [m]
        self.reserve_reached = False
        self.empty = False
        self._spec = None  # chain.Propulsion, built when parameters are checked
        self._point = None  # (inputs, OperatingPoint) of the last evaluation
        self._last_good = None  # OperatingPoint at the last valid inputs
        self._point_outputs = None  # (OperatingPoint, its outputs in FMU units): only the charge changes per step
        self._out = None  # outputs at the present inputs and charge
        self._input_problem = None
        self._init_problems = []
        self._fault = None  # an exception caught at an FMI entry point
        self._saturated = False
        for v in interface.VARIABLES:
            self.register_variable(self._declare(v))

    def _declare(self, v):
        kind = _TYPES[v.type]
        causality = getattr(Fmi2Causality, v.causality)
        variability = getattr(Fmi2Variability, v.variability)
        if v.causality == "output":
            getter = (lambda n=v.name: self._outputs()[n])
            return kind(v.name, causality=causality, variability=variability, description=v.description,
                        getter=getter)
        return kind(v.name, causality=causality, variability=variability, description=v.description,
                    getter=lambda n=v.name: self.values[n], setter=lambda x, n=v.name: self._set(n, x))

    # -- setting ----------------------------------------------------------------
    @_guarded(None)
    def _set(self, name, value):
        if name in _CLAMPED_INPUTS and value == value:
            var = interface.BY_NAME[name]
            clamped = min(max(value, var.low), var.high)
            if clamped != value:
                self.log(f"{name} = {value!r}{var.unit_suffix} is out of range {var.allowed()}: "
                         f"clamped to {clamped:g}", Fmi2Status.warning)
                value = clamped
        self.values[name] = value
        if interface.BY_NAME[name].causality == "parameter":
            self._spec = None
        self._point = self._out = None

    # -- checking ---------------------------------------------------------------
    def _parameter_problems(self):
        problems = [p for p in (v.problem(self.values[v.name]) for v in interface.PARAMETERS) if p]
        if problems:
            return problems
        spec = self._build_spec()
        if not spec.back_emf_constant > 0:
            problems.append(f"motor.no_load_current = {self.values['motor.no_load_current']!r} A with "
                            f"motor.resistance = {self.values['motor.resistance']!r} Ohm leaves no back-EMF: "
                            f"allowed no_load_current * resistance < motor.no_load_voltage "
                            f"= {self.values['motor.no_load_voltage']!r} V")
        if not spec.thrust_coefficient > 0:
            problems.append(f"propeller.zero_lift_angle = {self.values['propeller.zero_lift_angle']!r} rad "
                            f"leaves the blade no lift: allowed < downwash_factor * atan(pitch / (pi * "
                            f"diameter))")
        return problems

    def _build_spec(self):
        # numpy floats: a degenerate parameter set gives inf or nan (caught as not finite), not an exception
        fields = {v.field: np.float64(self.values[v.name]) * v.to_si if v.type == "Real" else self.values[v.name]
                  for v in interface.PARAMETERS if v.field}
        return chain.Propulsion(**fields)

    @_guarded(None)
    def exit_initialization_mode(self):
        problems = self._parameter_problems()
        weight = interface.BY_NAME["weight"].problem(self.values["weight"])
        if weight:
            problems.append(weight)
        self._init_problems = problems
        for p in problems:
            self.log(p, Fmi2Status.error)
        if problems:
            return
        self._spec = self._build_spec()
        self._point = self._out = None
        self._operating_point()
        if self._input_problem:
            self._init_problems = [self._input_problem]
            self.log(self._input_problem, Fmi2Status.error)
            return
        self.reserve_reached = self._remaining_charge() <= self._reserve_charge()

    # -- evaluating -------------------------------------------------------------
    def _capacity(self):
        return self.values["battery.capacity"] * interface.MAH  # [C]

    def _initial_charge(self):
        return self.values["battery.initial_state_of_charge"] * self._capacity()

    def _remaining_charge(self):
        return max(self._initial_charge() - self.used_charge, 0.0)

    def _reserve_charge(self):
        return self.values["battery.reserve_fraction"] * self._capacity()

    def _operating_point(self):
        """The chain at the present inputs; the last good one while an input is bad."""
        inputs = (self.values["trim"], self.values["throttle"], self.values["pitch"], self.values["weight"])
        if self._point is not None and self._point[0] == inputs:
            return self._point[1]
        problem = next((p for p in (interface.BY_NAME[n].problem(self.values[n])
                                    for n in ("throttle", "pitch", "weight")) if p), None)
        self._input_problem = problem
        if problem:
            return self._last_good
        if self._spec is None:  # a tunable parameter changed
            if self._init_problems:
                return None
            problems = self._parameter_problems()
            if problems:
                self._input_problem = problems[0]
                return self._last_good
            self._spec = self._build_spec()
        trim, throttle, pitch, weight = inputs
        with np.errstate(all="ignore"):  # a non-finite result is caught below, with a message
            if trim:
                point = chain.trim_point(self._spec, weight, pitch)
            else:
                point = chain.throttle_point(self._spec, throttle, weight, pitch)
        infinite = [k for k, v in point.as_dict().items() if not math.isfinite(float(v))]
        if infinite:
            self._input_problem = (f"the operating point is not finite ({', '.join(infinite)}) at weight = "
                                   f"{weight!r} N, pitch = {pitch!r} rad, throttle = {throttle!r}: the "
                                   f"parameters are beyond what the model can evaluate")
            return self._last_good
        saturated = bool(point.throttle_saturated)
        if saturated and not self._saturated:
            self.log(f"trim needs a duty cycle above 1 for weight = {weight:g} N at pitch = {pitch:g} rad: "
                     f"duty cycle 1 applied, thrust {float(point.total_thrust):.4g} N falls short",
                     Fmi2Status.warning)
        self._saturated = saturated
        self._point = (inputs, point)
        self._last_good = point
        return point

    def _outputs(self):
        # called once per output variable on every get: kept to a cache look-up
        out = self._out
        if out is None:
            out = self._out = self._evaluate()
        return out

    @_guarded(lambda: _ZERO_OUTPUTS)
    def _evaluate(self):
        point = self._operating_point()
        if point is None:  # parameters not yet valid: nothing to report but zeros
            return _ZERO_OUTPUTS
        if self._point_outputs is None or self._point_outputs[0] is not point:
            self._point_outputs = (point, {
                v.name: float(getattr(point, v.field)) / v.to_si if v.type == "Real"
                else bool(getattr(point, v.field))
                for v in interface.OUTPUTS if hasattr(point, v.field)})
        out = dict(self._point_outputs[1])
        remaining = self._remaining_charge()
        current = out["battery_current"]
        usable = max(remaining - self._reserve_charge(), 0.0)
        out["remaining_capacity"] = remaining / interface.MAH
        out["state_of_charge"] = remaining / self._capacity()
        out["remaining_endurance"] = (usable / current if current > 0 else
                                      (math.inf if usable > 0 else 0.0)) / interface.MINUTE  # [1] eq. (22)
        out["distance"] = self.distance
        out["reserve_reached"] = self.reserve_reached
        return out

    # -- saved state (fmi2GetFMUstate, fmi2SetFMUstate, serialization as JSON by pythonfmu) --
    @_guarded(dict)
    def _get_fmu_state(self):
        return {"values": dict(self.values), **{k: copy.copy(getattr(self, k)) for k in _EVOLVING}}

    @_guarded(None)
    def _set_fmu_state(self, state):
        self._fault = None
        self.values = dict(state["values"])
        for k in _EVOLVING:
            setattr(self, k, copy.copy(state[k]))
        self._spec = self._point = self._out = self._point_outputs = self._last_good = None

    # -- stepping ---------------------------------------------------------------
    @_guarded(False)
    def do_step(self, current_time, step_size):
        self._out = None
        if self._fault:
            self.log(f"at t = {current_time:g} s: step refused after an {self._fault}", Fmi2Status.error)
            return False
        if self._init_problems:
            self.log(f"at t = {current_time:g} s: step refused, the parameters are not valid: "
                     + "; ".join(self._init_problems), Fmi2Status.error)
            return False
        point = self._operating_point()
        if self._input_problem:
            self.log(f"at t = {current_time:g} s: {self._input_problem}; step refused", Fmi2Status.error)
            return False
        if point is None:
            self.log(f"at t = {current_time:g} s: step refused, the parameters are not valid",
                     Fmi2Status.error)
            return False
        if self.empty:
            self.log(f"at t = {current_time:g} s: the battery is empty; step refused", Fmi2Status.discard)
            return False
        current = float(point.battery_current)
        speed = float(point.forward_speed)
        remaining = self._remaining_charge()
        reserve = self._reserve_charge()
        if current * step_size >= remaining and current > 0:
            duration = remaining / current
            self.used_charge = self._initial_charge()
            self.distance += speed * duration
            self.empty = self.reserve_reached = True
            self.log(f"battery empty at t = {current_time + duration:.6g} s (battery current "
                     f"{current:.4g} A): step stopped there", Fmi2Status.discard)
            return False
        self.used_charge += current * step_size
        self.distance += speed * step_size
        if not self.reserve_reached and self._remaining_charge() <= reserve:
            self.reserve_reached = True
            at = current_time + (remaining - reserve) / current
            self.log(f"reserve reached at t = {at:.6g} s", Fmi2Status.warning)
        return True


# Everything that evolves during a run, besides the variable values: what a saved state holds.
_EVOLVING = ("used_charge", "distance", "reserve_reached", "empty", "_saturated", "_init_problems")
_ZERO_OUTPUTS = {v.name: (0.0 if v.type == "Real" else False) for v in interface.OUTPUTS}
