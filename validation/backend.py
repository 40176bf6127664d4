"""The FMU back end of the paper's problems (``multicopter.problems``): a vehicle in either FMU, asked as the
problems ask their back ends, through the fmpy driver (``fmu.PropulsionFmu``). It keeps one initialized instance per
problem setting, sets the inputs and reads the outputs by name, nothing else: every number comes from FMU outputs.
"""
import math

import numpy as np

from multicopter import constants

from .fmu import DEFAULT_FMU, PropulsionFmu


class FmuBackend:
    """A vehicle in an FMU (either), as ``multicopter.problems`` asks it.

    Parameters
    ----------
    vehicle : vehicles.Vehicle
        Its FMU parameters and weight.
    fmu : path
        The FMU.
    """

    def __init__(self, vehicle, fmu=DEFAULT_FMU):
        self.vehicle, self.fmu = vehicle, fmu
        self._instances = {}

    def _instance(self, settings):
        key = tuple(sorted(settings.items()))
        if key not in self._instances:
            self._instances[key] = PropulsionFmu(self.vehicle.start_values(settings), self.fmu)
        return self._instances[key]

    def parameter(self, name):
        """A parameter's value as the FMU holds it, from an instance already open whose settings leave it be."""
        open_ = next((p for key, p in self._instances.items() if name not in dict(key)), None)
        return (open_ or self._instance({})).get([name])[name]

    def start(self, settings, inputs, names=None):
        p = self._instance(settings)
        shape = np.broadcast_shapes(*(np.shape(x) for x in inputs.values()))
        if not shape:
            p.set(**inputs)
            return p.get()
        flat = {k: np.broadcast_to(x, shape).ravel() for k, x in inputs.items()}
        rows = []
        for k in range(math.prod(shape)):
            p.set(**{name: x[k].item() for name, x in flat.items()})
            rows.append(p.get())
        return {name: np.array([r[name] for r in rows]).reshape(shape) for name in rows[0]}

    def hover_to_reserve(self, settings, inputs, step):
        """Flown through a fresh instance, as a host would: steps of ``step`` until the reserve is within the
        next, where [1] eq. (22) at that step's current (the FMU's own explicit Euler) gives the rest. [min]"""
        def within_a_step(record):
            left = constants.MINUTE * record["remaining_endurance"]  # [s]
            return not math.isfinite(left) or left <= step

        with PropulsionFmu({**self.vehicle.start_values(settings), **inputs}, self.fmu) as p:
            records, _ = p.fly(math.inf, step, until=within_a_step)
        last = records[-1]
        return (last["time"] + constants.MINUTE * last["remaining_endurance"]) / constants.MINUTE

    def close(self):
        for p in self._instances.values():
            p.close()
        self._instances = {}

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
