"""Copy the CMU Matrice 100 recordings into the repository in a compact, lossless columnar form.

``python -m validation.dev.import_flights SRC DEST`` reads a directory in the dataset's layout (``parameters.csv``,
``flights/<flight>.csv.gz``) and writes ``DEST/flights.npz``: for every recording, the columns the replay reads
(``cmu_dataset.DATASET_COLUMNS``), each as ``<flight>/<column>``, float32 where every value of the column is a float32
(most of the sensor channels were recorded as such) and float64 elsewhere, so that every value reads back exactly as
the CSV's text parses. It then reads the archive back and compares value for value, and copies ``parameters.csv``.
The columns the replay does not read (``position_x/y``, ``angular_*``, ``linear_acceleration_*``) are left out; the
dataset has them (DEST/README.md).
"""
import argparse
import shutil
import sys
from pathlib import Path

import numpy as np

from ..readers.cmu_dataset import DATASET_COLUMNS, read_dataset_csv


def narrowest(values):
    """The column as float32 when that loses nothing, else as it is (float64)."""
    narrow = values.astype(np.float32)
    return narrow if np.array_equal(narrow.astype(np.float64), values, equal_nan=True) else values


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("source", type=Path, help="the dataset's directory (parameters.csv, flights/)")
    p.add_argument("dest", type=Path, help="where flights.npz and parameters.csv go")
    args = p.parse_args(argv)
    files = sorted(args.source.glob("flights/*.csv*"), key=lambda f: int(f.name.split(".")[0]))
    arrays, logs = {}, {}
    for f in files:
        flight = f.name.split(".")[0]
        logs[flight] = read_dataset_csv(f)
        for column in DATASET_COLUMNS:
            arrays[f"{flight}/{column}"] = narrowest(logs[flight][column])
    args.dest.mkdir(parents=True, exist_ok=True)
    out = args.dest / "flights.npz"
    np.savez_compressed(out, **arrays)
    with np.load(out) as back:
        for flight, columns in logs.items():
            for column in DATASET_COLUMNS:
                if not np.array_equal(back[f"{flight}/{column}"].astype(np.float64), columns[column]):
                    sys.exit(f"error: {flight}/{column} does not read back as written")
    shutil.copyfile(args.source / "parameters.csv", args.dest / "parameters.csv")
    print(f"{out}: {len(logs)} recordings, {sum(len(c['time']) for c in logs.values())} rows, "
          f"{len(DATASET_COLUMNS)} columns each, {out.stat().st_size / 1e6:.1f} MB; every value reads back exactly")
    return 0


if __name__ == "__main__":
    sys.exit(main())
