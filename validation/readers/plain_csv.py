"""The plain CSV form, for flight logs from elsewhere (README, "Flight logs"): ``time`` [s], ``battery_voltage`` [V],
``battery_current`` [A], one of ``vertical_speed`` [m/s, up] or ``altitude`` [m], one of ``tilt`` [deg; its magnitude,
so a signed pitch angle will do] or ``airspeed`` [m/s], and optionally ``airborne`` [0 or 1], ``ground_speed`` [m/s]
(with ``airspeed``: the head wind), ``airspeed``, ``altitude`` [m above sea level] and ``pressure`` [Pa, the static
pressure: the air density is taken at it, over the altitude's]; read into a ``FlightLog``."""
import numpy as np

from .log_record import FlightLog, LogError

PLAIN_REQUIRED = ("time", "battery_voltage", "battery_current")
PLAIN_EITHER = (("vertical_speed", "altitude"), ("tilt", "airspeed"))
PLAIN_OPTIONAL = ("airborne", "ground_speed", "pressure")


def from_plain(columns, path):
    """A FlightLog from the plain CSV form's columns (module docstring)."""
    vertical = columns["vertical_speed"] if "vertical_speed" in columns else \
        np.gradient(columns["altitude"], columns["time"])  # read_columns: two rows at least
    airborne = columns.get("airborne")
    if airborne is not None:
        bad = np.flatnonzero((airborne != 0) & (airborne != 1))
        if bad.size:
            raise LogError(f"{path}: row {int(bad[0]) + 1}, column airborne: {float(airborne[bad[0]])!r}: 0 or 1 is "
                           f"required")
        airborne = airborne == 1
    return FlightLog(path=str(path), time=columns["time"], battery_voltage=columns["battery_voltage"],
                     battery_current=columns["battery_current"], vertical_speed=vertical,
                     tilt=np.radians(np.abs(columns["tilt"])) if "tilt" in columns else None,
                     airspeed=columns.get("airspeed"), ground_speed=columns.get("ground_speed"),
                     altitude=columns.get("altitude"), airborne=airborne, pressure=columns.get("pressure"))
