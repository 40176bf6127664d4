"""A campaign of recorded flights in the CMU dataset's layout: its parameters.csv and its recordings.

A campaign directory holds ``parameters.csv`` and the recordings: ``flights/<flight>.csv`` or ``.csv.gz``, each in the
dataset's form or the plain form (``flightlog``), or ``flights.npz`` (the columnar copy shipped in
``validation/data/cmu-m100``, ``dev/import_flights.py``). ``parameters.csv`` has the columns ``flight`` and ``payload``
[g], and as the dataset's has them ``speed``, ``altitude``, ``date``, ``local_time``, ``route`` (each may be left out
for a user's own logs: a log without a route flies). ``validation/campaign.py`` replays them; ``logfit`` fits a vehicle
to them.
"""
import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .cmu_dataset import DATASET_COLUMNS, from_dataset
from .flightlog import read_log
from .log_record import LogError, check_time

SHIPPED = Path(__file__).resolve().parent.parent / "data" / "cmu-m100"
CAMPAIGN_COLUMNS = ("flight", "payload")  # required; the dataset's have OPTIONAL_COLUMNS too
OPTIONAL_COLUMNS = {"speed": "nan", "altitude": "", "date": "", "local_time": "", "route": ""}  # and their defaults
# The routes that fly: the dataset's delivery routes R1-R7 (R2-R7 change altitude on the way: parameters.csv writes
# their altitude as a sequence, e.g. 25-50-100-25) and the hovers H; their recordings make the energy error. The
# ground tests A1-A3 (motors off or turning without lifting the vehicle, which the model does not describe) are
# reported, not counted (GROUND_REASON).
CRUISE_ROUTES = tuple(f"R{k}" for k in range(1, 8))
FLYING_ROUTES = CRUISE_ROUTES + ("H",)
GROUND_REASON = "on the ground: motors off or turning without lifting, which the model does not describe"


def flies(route):
    """Whether a recording of this route is a flight the energy error counts and a fit uses: the dataset's R1-R7 and
    H; a user's log without a route ('')."""
    return route in FLYING_ROUTES or route == ""


@dataclass(frozen=True)
class Recording:
    """One recording of a campaign and its row of parameters.csv."""

    flight: str
    route: str
    speed: float  # commanded cruise speed [m/s]
    payload_g: float  # [g]
    cruise_altitude: object  # [m] above the take-off point: a number, a route's sequence as text ("25-50-100-25"), None
    date: str
    log: object  # flightlog.FlightLog


def read_campaign(directory, flights=None):
    """Every recording of a campaign directory, in parameters.csv's order.

    Parameters
    ----------
    directory : path
        ``parameters.csv`` and ``flights/`` or ``flights.npz`` (module docstring).
    flights : collection of str, optional
        Only these flights.

    Returns
    -------
    list of Recording
    """
    directory = Path(directory)
    table = directory / "parameters.csv"
    if not table.is_file():
        raise LogError(f"{directory}: no parameters.csv: a campaign directory has parameters.csv and flights/")
    with open(table, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in CAMPAIGN_COLUMNS if c not in (reader.fieldnames or ())]
        if missing:
            raise LogError(f"{table}: missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)}")
        rows = [{**OPTIONAL_COLUMNS, **{k: v for k, v in r.items() if v is not None}} for r in reader
                if flights is None or r["flight"] in flights]
    archive = directory / "flights.npz"
    stored = np.load(archive) if archive.is_file() else None
    recordings = []
    try:
        for k, row in enumerate(rows, start=1):
            try:
                speed, payload = float(row["speed"]), float(row["payload"])
            except ValueError:
                raise LogError(f"{table}: row {k}: speed and payload must be numbers (found {row['speed']!r}, "
                               f"{row['payload']!r})") from None
            altitude = cruise_altitude(row["altitude"], f"{table}: row {k}") if row["altitude"].strip() else None
            recordings.append(Recording(row["flight"], row["route"], speed, payload, altitude, row["date"],
                                        _campaign_log(directory, row["flight"], stored)))
    finally:
        if stored is not None:
            stored.close()
    return recordings


def cruise_altitude(text, where):
    """A route's altitude from parameters.csv: a number [m], or a sequence of numbers joined by '-' kept as text (the
    replay takes the altitude from the log)."""
    text = text.strip()
    try:
        return float(text)
    except ValueError:
        pass
    parts = text.split("-")
    try:
        [float(x) for x in parts]
    except ValueError:
        raise LogError(f"{where}: altitude {text!r} must be a number [m] or a sequence of them such as "
                       f"25-50-100-25") from None
    return text


def _campaign_log(directory, flight, stored):
    """One flight's log from the columnar archive or the flights/ folder."""
    if stored is not None:
        where = f"{directory / 'flights.npz'}[{flight}]"
        try:
            columns = {c: stored[f"{flight}/{c}"].astype(np.float64) for c in DATASET_COLUMNS}
        except KeyError as exc:
            raise LogError(f"{where}: no column {exc.args[0].split('/')[-1]}") from None
        check_time(where, columns["time"])
        return from_dataset(columns, where)
    for name in (f"{flight}.csv", f"{flight}.csv.gz"):
        path = directory / "flights" / name
        if path.is_file():
            return read_log(path)
    raise LogError(f"{directory / 'flights'}: no {flight}.csv or {flight}.csv.gz for flight {flight} of "
                   f"parameters.csv")
