"""``make bench``: a one-hour mission at 0.1 s steps through the FMU, against a trivial pythonfmu FMU.

Both FMUs have the same inputs and outputs (the numbers of each type are the
interface table's) and are driven by the same loop in the same
process: inputs set per segment, then per step one doStep, one getReal of
every Real output and one getBoolean of every Boolean output. The figures are
ratios to the trivial FMU, which measures fmpy's and pythonfmu's own cost.
"""
import string
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

from multicopter import interface

from .fmu import DEFAULT_FMU, PropulsionFmu
from .mission import run_mission
from .mission_file import Mission, Segment
from .problems import HOVER_SETTINGS
from .vehicles import load_vehicle

STEP = 0.1  # [s]
REPEATS = 3  # each FMU timed this many times, alternately; the fastest run counts
HOUR = 3600.0  # [s]
# A 25 Ah pack on the Table II-V vehicle lasts the hour: 10 min hover, 40 min cruise at 0.3 rad, 10 min hover.
SEGMENTS = ((600.0, 0.0), (2400.0, 0.3), (600.0, 0.0))  # (duration [s], pitch [rad])
PARAMETERS = {"battery.capacity": 25000.0}

# The trivial FMU's source; $-fields are filled from the interface table (trivial_slave).
TRIVIAL_SLAVE = string.Template('''
from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class BenchTrivial(Fmi2Slave):
    """Constant outputs: what fmpy and pythonfmu cost with no model behind them."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for name in $real_inputs:
            setattr(self, name, 1.0)
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        for name in $boolean_inputs:
            setattr(self, name, True)
            self.register_variable(Boolean(name, causality=Fmi2Causality.input,
                                           variability=Fmi2Variability.discrete))
        for i in range($real_outputs):
            setattr(self, f"r{i}", float(i))
            self.register_variable(Real(f"r{i}", causality=Fmi2Causality.output))
        for i in range($boolean_outputs):
            setattr(self, f"b{i}", False)
            self.register_variable(Boolean(f"b{i}", causality=Fmi2Causality.output,
                                           variability=Fmi2Variability.discrete))

    def do_step(self, current_time, step_size):
        return True
''')


def trivial_slave():
    """The trivial FMU's source, with as many inputs and outputs of each type as the propulsion FMU."""
    def names(variables, kind):
        return tuple(v.name for v in variables if v.type == kind)

    return TRIVIAL_SLAVE.substitute(real_inputs=names(interface.INPUTS, "Real"),
                                    boolean_inputs=names(interface.INPUTS, "Boolean"),
                                    real_outputs=len(names(interface.OUTPUTS, "Real")),
                                    boolean_outputs=len(names(interface.OUTPUTS, "Boolean")))


def build_trivial(directory):
    """Build the trivial FMU into ``directory``; its path."""
    from pythonfmu import FmuBuilder

    script = Path(directory) / "BenchTrivial.py"
    script.write_text(trivial_slave())
    return FmuBuilder.build_FMU(script, dest=directory)


def drive(instance, segments=SEGMENTS, step=STEP):
    """The benchmark loop; returns the number of steps taken."""
    reals = [n for n in instance.outputs if instance.variables[n].type == "Real"]
    bools = [n for n in instance.outputs if instance.variables[n].type == "Boolean"]
    real_vrs = [instance.variables[n].valueReference for n in reals]
    bool_vrs = [instance.variables[n].valueReference for n in bools]
    fmu = instance._fmu
    t, steps = 0.0, 0
    for duration, pitch in segments:
        instance.set(pitch=pitch, weight=14.7, trim=True)
        for _ in range(round(duration / step)):
            fmu.doStep(t, step)
            fmu.getReal(real_vrs)
            fmu.getBoolean(bool_vrs)
            t += step
            steps += 1
    return steps


def measure(make_instance):
    """(seconds, peak traced memory [bytes], steps): one drive timed, another traced (tracing slows it)."""
    instance = make_instance()
    try:
        start = time.perf_counter()
        steps = drive(instance)
        seconds = time.perf_counter() - start
    finally:
        instance.close()
    instance = make_instance()
    try:
        tracemalloc.start()
        drive(instance)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
        instance.close()
    return seconds, peak, steps


def main(fmu=DEFAULT_FMU):
    vehicle = load_vehicle("table2")
    parameters = vehicle.start_values(HOVER_SETTINGS, PARAMETERS)
    with tempfile.TemporaryDirectory(prefix="bench_") as tmp:
        trivial = build_trivial(tmp)
        measure(lambda: PropulsionFmu({}, trivial))  # warm-up: imports, first load
        base, ours = [], []
        for _ in range(REPEATS):
            base.append(measure(lambda: PropulsionFmu({}, trivial)))
            ours.append(measure(lambda: PropulsionFmu(parameters, fmu)))
        base_s, base_mem, steps = min(base)
        ours_s, ours_mem, _ = min(ours)
    mission = Mission("one hour", vehicle.with_parameters(**PARAMETERS),
                      tuple(Segment(f"segment {i + 1}", "hover" if p == 0 else "cruise", duration=d, pitch=p or None)
                            for i, (d, p) in enumerate(SEGMENTS)), step=STEP)
    start = time.perf_counter()
    result = run_mission(mission, fmu)
    runner_s = time.perf_counter() - start
    print(f"one-hour mission, {steps} steps of {STEP} s, same loop, same process, fastest of {REPEATS}:")
    print(f"  trivial pythonfmu FMU   {base_s:8.3f} s   peak traced memory {base_mem / 1024:8.1f} KiB")
    print(f"  MulticopterPropulsion   {ours_s:8.3f} s   peak traced memory {ours_mem / 1024:8.1f} KiB")
    print(f"  ratio                   {ours_s / base_s:8.2f}     memory ratio {ours_mem / max(base_mem, 1):8.2f}")
    print(f"  the mission runner (records every output, budget per segment): {runner_s:.3f} s, "
          f"{len(result.records)} records; {result.verdict}")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:2]))
