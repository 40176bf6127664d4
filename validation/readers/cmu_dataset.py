"""The CMU Matrice 100 dataset's flight logs (Rodrigues et al. 2021): ``time, wind_speed, wind_angle, battery_voltage,
battery_current, position_x/y/z, orientation_x/y/z/w, velocity_x/y/z, angular_*, linear_acceleration_*``, ``.csv`` or
``.csv.gz``; read into a ``FlightLog``."""
import numpy as np

from .log_record import FlightLog, LogError, read_columns

DATASET_COLUMNS = ("time", "wind_speed", "wind_angle", "battery_voltage", "battery_current", "position_z",
                   "orientation_x", "orientation_y", "orientation_z", "orientation_w", "velocity_x", "velocity_y",
                   "velocity_z")


def read_dataset_csv(path):
    """A recording in the CMU dataset's form, its columns as float64 arrays (``DATASET_COLUMNS`` at least)."""
    return read_columns(path, required=DATASET_COLUMNS)


def from_dataset(columns, path):
    """A FlightLog from the dataset's columns: tilt and vertical speed from the attitude quaternion and the
    body-frame velocity, the anemometer's reading as the airspeed.

    Notes
    -----
    ``velocity_*`` are in the body frame: rotated to the world by the attitude quaternion (body to world) they match
    the GNSS track (``../shared`` README; the vertical to correlation 0.95 with the altitude's rate). The anemometer
    on the vehicle reads the airflow relative to it, its own motion included: that is the airspeed.
    """
    x, y, z, w = (columns[f"orientation_{a}"] for a in "xyzw")
    norm = x * x + y * y + z * z + w * w
    bad = np.flatnonzero(~(norm > 0))
    if bad.size:
        raise LogError(f"{path}: row {int(bad[0]) + 1}, columns orientation_x/y/z/w: a zero quaternion is no attitude")
    # The world z row of the rotation matrix of the unit quaternion (body to world).
    r31, r32, r33 = 2 * (x * z - w * y) / norm, 2 * (y * z + w * x) / norm, 1 - 2 * (x * x + y * y) / norm
    v = np.stack([columns["velocity_x"], columns["velocity_y"], columns["velocity_z"]])
    vertical = r31 * v[0] + r32 * v[1] + r33 * v[2]
    horizontal = np.sqrt(np.maximum((v ** 2).sum(axis=0) - vertical ** 2, 0.0))
    return FlightLog(path=str(path), time=columns["time"], battery_voltage=columns["battery_voltage"],
                     battery_current=columns["battery_current"], vertical_speed=vertical,
                     tilt=np.arccos(np.clip(r33, -1.0, 1.0)), airspeed=columns["wind_speed"],
                     ground_speed=horizontal, altitude=columns["position_z"])
