"""A campaign of recorded flights: a directory of logs, with their parameters.csv where it has one.

A campaign directory holds the recordings, each in any form ``flightlog`` reads (``<flight>.csv``, ``.csv.gz``,
``.bin``, ``.ulg``; in the directory or in ``flights/``), or ``flights.npz`` (the columnar copy shipped in
``validation/data/cmu-m100``, ``dev/import_flights.py``), and optionally ``parameters.csv``. That has the columns
``flight`` (a log's file stem) and ``payload`` [g], and as the dataset's has them ``speed``, ``altitude``, ``date``,
``local_time``, ``route`` (each may be left out for a user's own logs: a log without a route flies). Without
``parameters.csv`` every log in the directory is a flight of its stem's name, without payload. A log that cannot be
replayed is left out of the campaign, with its reason (``Campaign.left_out``), and the rest go on. ``replay``
replays them; ``logfit`` fits a vehicle to them.
"""
import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .cmu_dataset import DATASET_COLUMNS, from_dataset
from .flightlog import SUFFIXES, read_log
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


class Campaign(list):
    """A campaign's recordings (a list of Recording), and ``left_out``: (flight, why) of each log that could not be
    replayed, in the order met."""

    def __init__(self, recordings=(), left_out=()):
        super().__init__(recordings)
        self.left_out = list(left_out)


def read_campaign(directory, flights=None, battery=None):
    """Every recording of a campaign directory, in parameters.csv's order (else its logs' names' order).

    Parameters
    ----------
    directory : path
        The logs, and ``parameters.csv`` or ``flights.npz`` where it has them (module docstring).
    flights : collection of str, optional
        Only these flights.
    battery : int, optional
        The battery monitor instance of the autopilots' logs (``flightlog.read_log``).

    Returns
    -------
    Campaign
        The recordings; a log that cannot be read is in ``left_out`` with its one-line reason.

    Raises
    ------
    LogError
        No directory, a parameters.csv that cannot be read, a directory with no logs.
    """
    directory = Path(directory)
    if not directory.is_dir():
        raise LogError(f"{directory}: no such directory" if not directory.exists() else
                       f"{directory}: not a directory: a campaign is a directory of logs")
    table = directory / "parameters.csv"
    if not table.is_file():
        return _logs_alone(directory, flights, battery)
    with open(table, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in CAMPAIGN_COLUMNS if c not in (reader.fieldnames or ())]
        if missing:
            raise LogError(f"{table}: missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)}")
        rows = [{**OPTIONAL_COLUMNS, **{k: v for k, v in r.items() if v is not None}} for r in reader
                if flights is None or r["flight"] in flights]
    archive = directory / "flights.npz"
    stored = np.load(archive) if archive.is_file() else None
    logs = log_files(directory) if stored is None else {}
    recordings = Campaign()
    try:
        for k, row in enumerate(rows, start=1):
            try:
                speed, payload = float(row["speed"]), float(row["payload"])
            except ValueError:
                raise LogError(f"{table}: row {k}: speed and payload must be numbers (found {row['speed']!r}, "
                               f"{row['payload']!r})") from None
            altitude = cruise_altitude(row["altitude"], f"{table}: row {k}") if row["altitude"].strip() else None
            try:
                log = _campaign_log(directory, row["flight"], stored, logs, battery)
            except LogError as exc:
                recordings.left_out.append((row["flight"], str(exc)))
                continue
            recordings.append(Recording(row["flight"], row["route"], speed, payload, altitude, row["date"], log))
    finally:
        if stored is not None:
            stored.close()
    return recordings


def log_files(directory):
    """The logs of a directory and of its flights/ folder, by name: {stem: path} (a stem once: the first met)."""
    found = {}
    for folder in (directory, directory / "flights"):
        if folder.is_dir():
            for path in sorted(folder.iterdir()):
                suffix = next((s for s in SUFFIXES if path.name.lower().endswith(s)), None)
                if suffix and path.is_file():
                    found.setdefault(path.name[:-len(suffix)], path)
    return found


def _logs_alone(directory, flights, battery):
    """A campaign of a directory without parameters.csv: each log a flight of its stem's name, no payload."""
    logs = log_files(directory)
    if not logs:
        raise LogError(f"{directory}: no parameters.csv and no logs ({', '.join(SUFFIXES)}): a campaign directory "
                       f"has its logs, and parameters.csv where they carry payloads")
    recordings = Campaign()
    for flight, path in logs.items():
        if flights is not None and flight not in flights:
            continue
        try:
            log = read_log(path, battery)
        except LogError as exc:
            recordings.left_out.append((flight, str(exc)))
            continue
        recordings.append(Recording(flight, "", float("nan"), 0.0, None, "", log))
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


def _campaign_log(directory, flight, stored, logs, battery=None):
    """One flight's log from the columnar archive, or its file in the directory or its flights/ folder."""
    if stored is not None:
        where = f"{directory / 'flights.npz'}[{flight}]"
        try:
            columns = {c: stored[f"{flight}/{c}"].astype(np.float64) for c in DATASET_COLUMNS}
        except KeyError as exc:
            raise LogError(f"{where}: no column {exc.args[0].split('/')[-1]}") from None
        check_time(where, columns["time"])
        return from_dataset(columns, where)
    path = logs.get(flight)
    if path is not None:
        return read_log(path, battery)
    raise LogError(f"{directory}: no log named {flight} ({', '.join(flight + s for s in SUFFIXES)}, here or in "
                   f"flights/) for flight {flight} of parameters.csv")
