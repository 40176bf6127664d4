"""Flight logs: a recording read by the reader of its form, checked, into a ``FlightLog`` (``log_record``).

Two forms are read (README, "Flight logs"), each by its module: the CMU Matrice 100 dataset's (``cmu_dataset``) and a
plain CSV for logs from elsewhere (``plain_csv``). Every problem with a log is a :class:`~.log_record.LogError` naming
the file, the row and the column. What the FMU is given for a log is ``validation.log_inputs``'.
"""
from pathlib import Path

from .cmu_dataset import DATASET_COLUMNS, from_dataset
from .log_record import LogError, open_text, read_columns
from .plain_csv import PLAIN_EITHER, PLAIN_REQUIRED, from_plain


def read_log(path):
    """A flight log from a file of either form (the dataset's, by its orientation columns; else the plain form)."""
    path = Path(path)
    if not path.is_file():
        raise LogError(f"{path}: no such file" if not path.exists() else f"{path}: not a file")
    text = open_text(path)
    if "orientation_w" in text.partition("\n")[0]:
        return from_dataset(read_columns(path, DATASET_COLUMNS, text=text), path)
    return from_plain(read_columns(path, PLAIN_REQUIRED, PLAIN_EITHER, text), path)
