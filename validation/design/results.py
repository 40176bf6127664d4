"""A sweep's rows as Arrow tables, written chunk by chunk to Parquet or CSV."""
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


class Writer:
    """Parquet or CSV, by the output's suffix, written chunk by chunk."""

    def __init__(self, path):
        self.path, self.writer = Path(path), None
        if self.path.suffix not in (".parquet", ".csv"):
            raise SweepFileError(f"--out {path}: allowed a .parquet or a .csv file")

    def write(self, table):
        import pyarrow.csv as pacsv
        import pyarrow.parquet as pq

        if self.writer is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            # dictionary pages for the component names only: tried on every float column they cost 8x the time
            self.writer = (pq.ParquetWriter(self.path, table.schema, use_dictionary=list(GROUPS))
                           if self.path.suffix == ".parquet" else pacsv.CSVWriter(self.path, table.schema))
        self.writer.write_table(table)

    def close(self):
        if self.writer is not None:
            self.writer.close()
