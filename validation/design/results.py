"""A sweep's rows as Arrow tables, written chunk by chunk to one Parquet or CSV file, or to a Parquet dataset: a
directory of one file per chunk."""
from pathlib import Path

import numpy as np

from ..readers.catalogues import GROUPS, SweepFileError


def to_table(sweep, columns, units):
    """The chunk as an Arrow table: component names dictionary-encoded, each column's unit in its metadata."""
    import pyarrow as pa

    arrays, fields = [], []
    for name, values in columns.items():
        if name in GROUPS:
            array = pa.DictionaryArray.from_arrays(pa.array(values.astype(np.int32)),
                                                   pa.array(sweep.catalogues[name].names))
        else:
            array = pa.array(values)
        arrays.append(array)
        fields.append(pa.field(name, array.type, metadata={"unit": units[name]} if name in units else None))
    return pa.Table.from_arrays(arrays, schema=pa.schema(fields))


# dictionary pages for the component names only: tried on every float column they cost 8x the time
DICTIONARY = list(GROUPS)
PART = "part-{:05d}.parquet"  # a dataset's file of chunk k: names in the chunks' order, as readers list them


def is_dataset(path):
    """Whether ``--out`` names a directory, a Parquet dataset (a path without a suffix), rather than one file."""
    return Path(path).suffix == ""


def empty_dataset(path):
    """The dataset directory at ``path`` (absolute, for workers elsewhere), made, without the part files an earlier
    sweep left (a reader would take them in too); other files are left."""
    directory = Path(path).resolve()
    if directory.exists() and not directory.is_dir():
        raise SweepFileError(f"--out {path}: a file; a path without a suffix is a dataset's directory")
    directory.mkdir(parents=True, exist_ok=True)
    for old in directory.glob(PART.replace("{:05d}", "*")):
        old.unlink()
    return directory


def write_part(directory, k, table):
    """Chunk k's rows as the dataset's k-th file."""
    import pyarrow.parquet as pq

    pq.write_table(table, Path(directory) / PART.format(k), use_dictionary=DICTIONARY)


class Writer:
    """Parquet or CSV, by the output's suffix, written chunk by chunk."""

    def __init__(self, path):
        self.path, self.writer = Path(path), None
        if self.path.suffix not in (".parquet", ".csv"):
            raise SweepFileError(f"--out {path}: allowed a .parquet or a .csv file, or a directory (a path without a "
                                 f"suffix) for a Parquet dataset of one file per chunk")

    def write(self, table):
        import pyarrow.csv as pacsv
        import pyarrow.parquet as pq

        if self.writer is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.writer = (pq.ParquetWriter(self.path, table.schema, use_dictionary=DICTIONARY)
                           if self.path.suffix == ".parquet" else pacsv.CSVWriter(self.path, table.schema))
        self.writer.write_table(table)

    def close(self):
        if self.writer is not None:
            self.writer.close()
