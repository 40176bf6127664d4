"""Bad parameter and input cases: what the FMU answers a host (README.md's table, tests/test_bad_inputs.py).

Each case: (variable, value, when[, other settings]). "init": set before
fmi2ExitInitializationMode (with the other settings, if any); "run": set
after it, before the first fmi2DoStep(0, 1 s). ``run_case`` drives
the FMU through validation.fmu.PropulsionFmu and reports the statuses the host sees and
the first message the FMU logged at warning level or above. (pythonfmu 0.7
returns fmi2OK for every call but doStep, which can return fmi2Discard; the
level of a problem is the log message's status.)
"""
import math

from ..fmu import FmuError, PropulsionFmu

STATUS = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")
NAN = math.nan

CASES = [
    ("propeller.diameter", 0.0, "init"),
    ("propeller.diameter", -0.254, "init"),
    ("propeller.diameter", NAN, "init"),
    ("propeller.pitch", 0.0, "init"),
    ("propeller.blade_count", 0, "init"),
    ("propeller.aspect_ratio", 0.0, "init"),
    ("propeller.downwash_factor", 1.5, "init"),
    ("propeller.zero_lift_angle", 0.3, "init"),
    ("propeller.lift_slope", -6.11, "init"),
    ("motor.kv", 0.0, "init"),
    ("motor.kv", -890.0, "init"),
    ("motor.no_load_voltage", 0.0, "init"),
    ("motor.no_load_current", 150.0, "init"),
    ("motor.resistance", -0.1, "init"),
    ("motor.max_current", 0.0, "init"),
    ("esc.max_current", -30.0, "init"),
    ("esc.resistance", -0.008, "init"),
    ("battery.capacity", 0.0, "init"),
    ("battery.capacity", NAN, "init"),
    ("battery.voltage", -12.0, "init"),
    ("battery.resistance", -0.01, "init"),
    ("battery.reserve_fraction", 1.0, "init"),
    ("battery.reserve_fraction", -0.2, "init"),
    ("battery.initial_state_of_charge", 0.0, "init"),
    ("battery.initial_state_of_charge", 1.5, "init"),
    ("battery.max_discharge_rate", -1.0, "init"),
    ("vehicle.rotor_count", 0, "init"),
    ("vehicle.frontal_area", 0.0, "init"),
    ("vehicle.drag_c2", 0.0, "init"),
    ("vehicle.controller_current", -1.0, "init"),
    ("environment.altitude", 20000.0, "init"),
    ("environment.temperature", -300.0, "init"),
    ("weight", 0.0, "init"),
    ("weight", -14.7, "init"),
    ("throttle", 1.5, "run"),
    ("throttle", -0.5, "run"),
    ("throttle", NAN, "run"),
    ("pitch", 2.0, "run"),
    ("pitch", -0.3, "run"),
    ("pitch", NAN, "run"),
    ("weight", NAN, "run"),
    ("weight", 1e7, "run"),
    ("weight", 60.0, "run"),
    ("environment.temperature", NAN, "run"),
    ("battery.capacity", 1.0, "init"),  # empties within the first 1 s step
    ("battery.cell_count", 0, "init"),
    ("battery.cell_exponential_charge", 0.0, "init"),
    ("battery.cell_nominal_charge", 1.0, "init"),
    ("battery.cell_exponential_voltage", 4.3, "init", {"battery.discharge_curve": True}),  # above V_full
    ("battery.cell_nominal_charge", 0.05, "init", {"battery.discharge_curve": True}),  # before f_exp
    ("climb_rate", 60.0, "run"),
    ("climb_rate", NAN, "run"),
    ("head_wind", -150.0, "run"),
    ("propeller.thrust_coefficient", -0.1, "init"),
    ("propeller.power_coefficient", NAN, "run"),  # tunable
    ("propeller.power_coefficient", 5e-324, "init"),  # subnormal: no propeller has it, 0 means eq. (6)
    ("propeller.table[2].speed", 1000.0, "init",  # below point 1
     {"propeller.table_points": 2, "propeller.table[1].speed": 3000.0, "propeller.table[1].thrust_coefficient": 0.1,
      "propeller.table[1].power_coefficient": 0.05, "propeller.table[2].thrust_coefficient": 0.11,
      "propeller.table[2].power_coefficient": 0.05}),
    ("propeller.table_points", 30, "init"),
    ("battery.voltage", 22.2, "init", {"battery.discharge_curve": True}),  # a 6S pack on the 3 cells' curve
    ("propeller.reynolds_thrust_exponent", 2.0, "init"),
]


def run_case(fmu, unzipdir, name, value, when, others=None):
    """(answer, level, message): the statuses the host sees; the level and text of the first warning or
    worse the FMU logged."""
    statuses = []
    log = []

    def call(label, f, *args, **kwargs):
        try:
            result = f(*args, **kwargs)
            statuses.append(f"{label} OK")  # fmpy returns quietly on OK and Warning
            return result
        except FmuError as exc:
            statuses.append(f"{label} {STATUS[exc.status]}")
            log.extend(exc.messages)

    settings = {**(others or {}), name: value} if when == "init" else {}
    p = call("exitInitializationMode", PropulsionFmu, settings, fmu, unzipdir=unzipdir,
             refuse_logged_errors=False)
    if p is not None:
        with p:
            if when == "run":
                call(f"set {name}", p.set, **{name: value})
            call("doStep", p.step, 1.0)
        log = p.messages
    label, _, text = next((m for m in log if not m.startswith("[OK]")), "").partition("] ")
    return "; ".join(statuses), label.lstrip("[").capitalize(), text


def render_table(rows):
    """The README table: one row per case, with what each FMU answered ({kind: [run_case result]})."""
    kinds = list(rows)
    lines = ["| # | variable | value | set | " + " | ".join(f"{k} FMU answers" for k in kinds)
             + " | message logged (the same by both) |", "|---|---|---|---|" + "---|" * len(kinds) + "---|"]
    for i, (name, value, when, *others) in enumerate(CASES):
        shown = "NaN" if isinstance(value, float) and math.isnan(value) else f"{value:g}"
        if name == "battery.capacity" and value == 1.0:
            when = "init (empties in the 1st step)"
        for k, v in (others[0] if others else {}).items():
            when += f", with {k} = {str(v).lower()}"
        answers = [f"{rows[k][i][0]}; logged at {rows[k][i][1]}" if rows[k][i][1] else rows[k][i][0] for k in kinds]
        message = rows[kinds[0]][i][2].replace("|", "/")
        lines.append(f"| {i + 1} | `{name}` | {shown} | {when} | " + " | ".join(answers) + f" | {message} |")
    return "\n".join(lines) + "\n"
