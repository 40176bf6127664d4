"""Flight logs: a recording read by the reader of its form, checked, into a ``FlightLog`` (``log_record``).

Four forms are read (README, "Flight logs"), each by its module: the CMU Matrice 100 dataset's (``cmu_dataset``), a
plain CSV for logs from elsewhere (``plain_csv``), ArduPilot's DataFlash (``dataflash``, ``.bin``) and PX4's ULog
(``ulog``, ``.ulg``). Every problem with a log is a :class:`~.log_record.LogError` naming the file, and the row and
column where there is one. What the FMU is given for a log is ``validation.log_inputs``'.
"""
from pathlib import Path

from .cmu_dataset import DATASET_COLUMNS, from_dataset
from .dataflash import read_dataflash
from .log_record import LogError, open_text, read_columns
from .plain_csv import PLAIN_EITHER, PLAIN_REQUIRED, from_plain
from .ulog import read_ulog

# The autopilots' forms, by file suffix (any case: ArduPilot writes .BIN on an SD card).
AUTOPILOT_READERS = {".bin": read_dataflash, ".ulg": read_ulog}
SUFFIXES = (".csv", ".csv.gz", *AUTOPILOT_READERS)  # every form a campaign directory's logs may have


def read_log(path, battery=None):
    """A flight log from a file of any form: a DataFlash or ULog file by its suffix; a CSV file in the dataset's
    form (by its orientation columns) or else the plain form. ``battery`` picks an autopilot log's battery monitor
    instance (default: the first that measures a current); a CSV form has one."""
    path = Path(path)
    if not path.is_file():
        raise LogError(f"{path}: no such file" if not path.exists() else f"{path}: not a file")
    reader = AUTOPILOT_READERS.get(path.suffix.lower())
    if reader is not None:
        return reader(path, battery)
    text = open_text(path)
    if "orientation_w" in text.partition("\n")[0]:
        return from_dataset(read_columns(path, DATASET_COLUMNS, text=text), path)
    return from_plain(read_columns(path, PLAIN_REQUIRED, PLAIN_EITHER, text), path)
