"""Build the closed-loop example's two small FMUs (``validation/system.py`` writes the SSP package around them).

``VerticalDynamics.fmu`` (thrust in, altitude and vertical speed out, ground contact) and
``AltitudeController.fmu`` (altitude and vertical speed in, throttle out) are FMI 2.0 co-simulation FMUs on the
native propulsion FMU's glue, built by its ``native.package``: the glue (``fmu_src/native``: values, logging,
range checks, saved and serialized states), their policy (``fmu_src/system``: ``config.h``, ``small.c``), one
model file each (``vertical.c``, ``controller.c``), the variable table below generated into
``variables.h``/``variables.c`` and the modelDescription; linux64 (and win64 where the cross-compiler is), the
sources inside, fixed timestamps.

Usage: python -m fmu_build.system [FOLDER]
"""
from pathlib import Path

from multicopter import __version__, interface, messages

from . import ROOT, SOURCES, native
from .description import LOG_CATEGORIES, UNBOUNDED as INF, Fmu, guid_of, model_description

SYSTEM = SOURCES / "system"


def _variable(name, kind, causality, start, low, high, unit, description):
    """A small FMU's variable as the interface's are (``multicopter.interface.Variable``)."""
    return interface.Variable(name, kind, causality, description, unit, start, low, high)


# each small FMU's C model, its description, and its variables in value-reference order
MODELS = {
    "VerticalDynamics": ("vertical.c", "Vertical dynamics of a multicopter: m dv/dt = thrust - weight - drag v|v|, "
                         "on the ground until the thrust lifts it", [
        _variable("weight", "Real", "parameter", 14.7, 1e-3, 1e6, "N", "Weight of the vehicle with its payload, G = m g"),
        _variable("gravity", "Real", "parameter", interface.G, 1.0, 30.0, "m/s2", "Gravitational acceleration g"),
        _variable("drag", "Real", "parameter", 0.05, 0.0, 1e3, "N.s2/m2", "Vertical drag coefficient (drag = drag v|v|)"),
        _variable("thrust", "Real", "input", 0.0, 0.0, 1e6, "N", "Total thrust of the rotors, up"),
        _variable("altitude", "Real", "output", 0.0, 0.0, INF, "m", "Height above the ground z"),
        _variable("vertical_speed", "Real", "output", 0.0, -INF, INF, "m/s", "Vertical speed v, up positive"),
        _variable("on_ground", "Boolean", "output", 1.0, 0.0, 1.0, "", "On the ground: z = 0 and thrust <= weight"),
    ]),
    "AltitudeController": ("controller.c", "Altitude controller: take off, climb, hold, descend, land; PI on the "
                           "altitude error with damping on the vertical-speed error, clamped, anti-windup", [
        _variable("target_altitude", "Real", "parameter", 10.0, 0.1, 1e4, "m", "Altitude to climb to and hold"),
        _variable("takeoff_time", "Real", "parameter", 1.0, 0.0, 1e6, "s", "Time the climb starts (motors off before)"),
        _variable("climb_rate", "Real", "parameter", 1.0, 0.01, 20.0, "m/s", "Rate of the commanded climb"),
        _variable("hold_time", "Real", "parameter", 30.0, 0.0, 1e6, "s", "Time the target altitude is held"),
        _variable("descent_rate", "Real", "parameter", 0.5, 0.01, 20.0, "m/s", "Rate of the commanded descent"),
        _variable("landed_altitude", "Real", "parameter", 0.05, 0.0, 10.0, "m",
         "Below this after the descent the vehicle has landed: motors off"),
        _variable("hover_throttle", "Real", "parameter", 0.5, 0.0, 1.0, "1", "Feed-forward: the throttle that hovers"),
        _variable("kp", "Real", "parameter", 0.06, 0.0, 100.0, "1/m", "Proportional gain on the altitude error"),
        _variable("ki", "Real", "parameter", 0.02, 0.0, 100.0, "1/(m.s)", "Integral gain on the altitude error"),
        _variable("kd", "Real", "parameter", 0.07, 0.0, 100.0, "s/m", "Damping gain on the vertical-speed error"),
        _variable("throttle_min", "Real", "parameter", 0.0, 0.0, 1.0, "1", "Lowest throttle commanded in flight"),
        _variable("throttle_max", "Real", "parameter", 1.0, 0.0, 1.0, "1", "Highest throttle commanded"),
        _variable("altitude", "Real", "input", 0.0, -1e4, 1e4, "m", "Measured altitude z"),
        _variable("vertical_speed", "Real", "input", 0.0, -1e3, 1e3, "m/s", "Measured vertical speed v"),
        _variable("throttle", "Real", "output", 0.0, 0.0, 1.0, "1", "Throttle command to the propulsion"),
        _variable("altitude_setpoint", "Real", "output", 0.0, 0.0, INF, "m", "Commanded altitude r of the profile"),
        _variable("clamped", "Boolean", "output", 0.0, 0.0, 1.0, "", "The throttle is held at a limit"),
        _variable("integral", "Real", "local", 0.0, -INF, INF, "m.s", "Integral of the altitude error"),
    ]),
}
# which outputs depend on which inputs at once (direct feedthrough): the master orders its calls by these
FEEDTHROUGH = {"VerticalDynamics": {"on_ground": ["thrust"]},
               "AltitudeController": {"throttle": ["altitude", "vertical_speed"], "clamped": ["altitude",
                                                                                                  "vertical_speed"]}}
UNITS = {"N": dict(kg=1, m=1, s=-2), "m/s2": dict(m=1, s=-2), "N.s2/m2": dict(kg=1, m=-1), "m": dict(m=1),
         "m/s": dict(m=1, s=-1), "s": dict(s=1), "1": {}, "1/m": dict(m=-1), "1/(m.s)": dict(m=-1, s=-1),
         "s/m": dict(s=1, m=-1), "m.s": dict(m=1, s=1)}


POLICY = ("config.h", "small.h", "small.c")  # in fmu_src/system: the small FMUs' part of the native glue


def description(name):
    """The small FMU ``name`` as its modelDescription says it."""
    source, text, table = MODELS[name]
    return Fmu(name, text, "multicopter-fmu fmu_build.system", tuple(table), UNITS,
               native.glue_interfaces(model_exchange=False), author=interface.AUTHOR, version=__version__,
               sources=native.glued(("small.c", source, "variables.c")), log_categories=LOG_CATEGORIES,
               feedthrough=FEEDTHROUGH[name])


def build_fmu_of(name, folder):
    """One small FMU in ``folder``; returns its path."""
    fmu = description(name)
    source = MODELS[name][0]
    header, body = native.variable_table(fmu, guid_of(model_description(fmu)))
    files = {file: (SYSTEM / file).read_bytes() for file in (*POLICY, source)}
    files.update({"variables.h": header, "variables.c": body, "messages.h": messages.c_header()})
    path, _ = native.package(fmu, files, Path(folder) / f"{name}.fmu")
    return path


if __name__ == "__main__":
    import argparse

    cli = argparse.ArgumentParser(description="Build the closed-loop example's VerticalDynamics.fmu and "
                                              "AltitudeController.fmu (`python -m validation.system` writes the SSP "
                                              "package with them).")
    cli.add_argument("folder", nargs="?", default=str(ROOT / "build" / "system"),
                     help="where to write them (default: %(default)s)")
    folder = Path(cli.parse_args().folder)
    folder.mkdir(parents=True, exist_ok=True)
    for name in ("VerticalDynamics", "AltitudeController"):
        print(build_fmu_of(name, folder))
