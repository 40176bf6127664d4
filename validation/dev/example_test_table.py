"""Write the example test table shipped beside ``validation/vehicles/measured/table2_tested.toml``: a manufacturer's
table of the Tables II-V vehicle's propulsion written from the model at its own constants, with 1 % seeded noise on
each measured column, so that the form, the fit and its figure can be tried on a table whose answer is known. It
is not a measurement: the file says so in its notes.

    python -m validation.dev.example_test_table [OUT.csv]
"""
import sys
from pathlib import Path

import numpy as np

from multicopter import flight, powertrain
from multicopter.constants import RPM

from ..readers.vehicles import VEHICLES, load_vehicle

OUT = VEHICLES / "measured" / "table2_test_table.csv"
NOISE, SEED = 0.01, 31  # the relative Gaussian error of each measured column, and its seed
THROTTLE = np.linspace(0.3, 1.0, 15)
KGF = 9.80665  # [N]


def write(path=OUT):
    vehicle = load_vehicle("table2")
    point = powertrain.throttle_point(flight.propulsion(vehicle.all_parameters()), THROTTLE, vehicle.weight)
    rng = np.random.default_rng(SEED)

    def measured(x):
        return np.asarray(x) * (1 + NOISE * rng.standard_normal(len(THROTTLE)))
    columns = {"throttle (%)": 100 * THROTTLE, "voltage (V)": measured(point.esc_voltage),
               "current (A)": measured(point.esc_current), "thrust (g)": measured(point.thrust) / KGF * 1000,
               "speed (rpm)": measured(point.motor_speed) / RPM, "torque (N·m)": measured(point.torque)}
    notes = ["# An example of a manufacturer's propulsion table, NOT a measurement: the Tables II-V vehicle's",
             "# motor, ESC and propeller (validation/vehicles/table2.toml, [1] eq. (6)) written from the model with",
             "# 1 % seeded noise on each measured column by `python -m validation.dev.example_test_table`."]
    rows = [",".join(f"{c[k]:.6g}" for c in columns.values()) for k in range(len(THROTTLE))]
    Path(path).write_text("\n".join(notes + [",".join(columns)] + rows) + "\n")
    return path


if __name__ == "__main__":
    print(f"written: {write(*sys.argv[1:])}")
