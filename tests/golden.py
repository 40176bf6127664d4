"""Long runs of the FMU whose every output is kept (tests/data/golden.json).

The file was recorded from the FMU of commit 84be6f4, before the slave's
model code moved into ``multicopter.flight``; ``test_golden.py`` checks that
today's FMU reproduces every output recorded then (outputs added since, such
as battery_voltage, are not in it), to GOLDEN_TOLERANCE. Each run is its
records, by output name, and the messages logged. Regenerate it only for a
deliberate change of behaviour: ``python tests/golden.py FMU``.
"""
import json
import sys
from pathlib import Path

from validation.fmu import FmuError, PropulsionFmu

GOLDEN = Path(__file__).resolve().parent / "data" / "golden.json"
# Relative, on every output. The file was written on one machine and is checked on others: numpy's loops for exp,
# log, power and arctan, and the BLAS, differ in the last bit between CPUs (AVX-512, AVX2, SSE kernels), and the
# chain's root finding carries such a bit through to ~1e-14 of an output over 400 steps. 1e-12 (~4500 ulp) is the
# bar the native FMU, another implementation, meets against the same file; a run twice on one machine is the same to
# the last bit (test_golden.py).
GOLDEN_TOLERANCE = 1e-12
HOVER = {"esc.loaded_supply": False, "weight": 14.7, "trim": True, "pitch": 0.0}


def _record(p, rows):
    rows.append({"time": p.time, **p.get()})


def hover_to_reserve(fmu):
    """Table II hover at 1 s steps until the battery is empty (past the reserve).

    Returns every output at every step, and the messages the FMU logged.
    """
    rows = []
    with PropulsionFmu(HOVER, fmu) as p:
        _record(p, rows)
        while True:
            try:
                p.step(1.0)
            except FmuError:
                break
            _record(p, rows)
        _record(p, rows)
        return rows, p.messages


def changing_inputs(fmu):
    """Throttle and trim mode, pitch, weight (saturating) and altitude changing step by step; as above."""
    rows = []
    with PropulsionFmu({"battery.capacity": 800.0, "battery.resistance": 0.05}, fmu) as p:
        for k in range(400):
            trim = (k // 50) % 2 == 0
            p.set(trim=trim, throttle=(k % 37) / 36, pitch=0.004 * (k % 300), weight=10.0 + 0.12 * (k % 450),
                  **{"environment.altitude": 10.0 + 5.0 * k})
            _record(p, rows)
            try:
                p.step(0.7)
            except FmuError:
                break
        _record(p, rows)
        return rows, p.messages


def survey_mission(fmu):
    """The shipped survey mission through the mission runner: every record (no messages kept)."""
    from validation.planning.mission import run_mission
    from validation.readers.mission_file import MISSIONS, load_mission

    return run_mission(load_mission(MISSIONS / "survey.toml"), fmu).records, []


def record(fmu):
    return {run: dict(zip(("rows", "messages"), f(fmu))) for run, f in
            (("hover_to_reserve", hover_to_reserve), ("changing_inputs", changing_inputs),
             ("survey_mission", survey_mission))}


if __name__ == "__main__":
    data = record(sys.argv[1])
    GOLDEN.write_text(json.dumps(data))  # json writes floats with repr: exact round trip
    print(GOLDEN, {k: (len(v["rows"]), len(v["messages"])) for k, v in data.items()})
