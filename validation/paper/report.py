"""Compare the FMU's answers with the published tables, and write the comparison."""
import csv
import io
import math
import os
import tomllib
from dataclasses import dataclass
from pathlib import Path

from ..fmu import DEFAULT_FMU, ROOT
from ..tables import fixed_width, markdown
from .fmu_problems import all_problems
from ..readers.vehicles import load_vehicle

PUBLISHED = Path(__file__).resolve().parent.parent / "data" / "published.toml"
REFERENCES = {"ecalc": "eCalc", "dji": "DJI", "experiment": "Experiment"}
COLUMNS = ("table", "vehicle", "quantity", "unit", "source", "published", "ours", "error", "tolerance", "verdict")


@dataclass(frozen=True)
class Row:
    """One published value beside the FMU's."""

    table: str
    vehicle: str
    quantity: str
    unit: str
    source: str  # Proposed, eCalc, DJI or Experiment
    published: float
    ours: float
    error: float  # relative, or absolute in the unit for % and deg
    absolute: bool
    tolerance: float
    verdict: str  # pass, FAIL, fitted or reference

    def cells(self):
        err = (f"{self.error:+.2f} {'pt' if self.unit == '%' else self.unit}" if self.absolute
               else f"{100 * self.error:+.2f} %")
        tol = (f"{self.tolerance:g} {'pt' if self.unit == '%' else self.unit}" if self.absolute
               else f"{100 * self.tolerance:g} %") if self.source == "Proposed" else ""
        return (self.table, self.vehicle, self.quantity, self.unit, self.source, f"{self.published:g}",
                f"{self.ours:.4g}" if abs(self.ours) < 1e4 else f"{self.ours:.1f}", err, tol, self.verdict)


def load_published(path=PUBLISHED):
    """The published data file: {'tolerance': ..., 'units': ..., 'value': [...]}."""
    return tomllib.loads(Path(path).read_text())


def tolerance_for(quantity, unit, tolerance):
    """(tolerance, absolute) for a quantity, from the data file's [tolerance]."""
    if unit == "deg":
        return tolerance["angle"], True
    if unit == "%":
        return tolerance["percentage_points"], True
    if quantity == "max_distance":
        return tolerance["max_distance_relative"], False
    return tolerance["relative"], False


def compare(fmu=DEFAULT_FMU, published=None, with_results=False):
    """Drive the FMU through every published configuration; one Row per published value.

    With ``with_results``, also the problems' answers by (vehicle, overrides).
    """
    published = published or load_published()
    results = {}
    rows = []
    for entry in published["value"]:
        overrides = entry.get("parameters", {})
        key = (entry["vehicle"], tuple(sorted(overrides.items())))
        if key not in results:
            vehicle = load_vehicle(entry["vehicle"]).with_parameters(**overrides)
            results[key] = all_problems(vehicle, fmu)
        quantity = entry["quantity"]
        unit = published["units"][quantity]
        ours = results[key].get(quantity, math.nan)
        tol, absolute = tolerance_for(quantity, unit, published["tolerance"])
        table = entry["table"] + (" (" + ", ".join(f"{k} = {v}" for k, v in overrides.items()) + ")"
                                  if overrides else "")
        for source_key, source in (("proposed", "Proposed"), *REFERENCES.items()):
            if source_key not in entry:
                continue
            value = float(entry[source_key])
            error = ours - value if absolute else (ours - value) / value
            if source == "Proposed":
                ok = abs(error) <= tol
                verdict = "fitted" if entry.get("fitted") else ("pass" if ok else "FAIL")
            else:
                verdict = "reference"
            rows.append(Row(table, entry["vehicle"], quantity, unit, source, value, ours, error, absolute, tol,
                            verdict))
    return (rows, results) if with_results else rows


def failures(rows):
    """Every Proposed value out of tolerance (a value that could not be computed counts too)."""
    return [r for r in rows if r.verdict == "FAIL" or (r.source == "Proposed" and not math.isfinite(r.ours))]


def text_table(rows):
    """The comparison as a fixed-width table for the terminal."""
    return fixed_width(COLUMNS, [r.cells() for r in rows])


def markdown_table(rows):
    """The same table in Markdown."""
    return markdown(COLUMNS, [r.cells() for r in rows])


def csv_text(rows):
    """Machine-readable rows: numbers unformatted, errors as fractions or in the unit."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(COLUMNS + ("error_is_absolute",))
    for r in rows:
        writer.writerow((r.table, r.vehicle, r.quantity, r.unit, r.source, r.published, repr(r.ours),
                         repr(r.error), repr(r.tolerance) if r.source == "Proposed" else "", r.verdict,
                         r.absolute))
    return buffer.getvalue()


PROPELLER_NOTE = ("The paper's vehicles fly its propeller model, [1] eq. (6) with its constants ([propeller] model = "
                  "\"paper\" in their files); a vehicle file that names no model flies the database model.")


def summary(rows):
    """One line: how many Proposed values pass, fail, and were fitted."""
    proposed = [r for r in rows if r.source == "Proposed"]
    n_fail = len(failures(rows))
    n_fit = sum(r.verdict == "fitted" for r in proposed)
    return (f"{len(proposed) - n_fail - n_fit} passed, {n_fail} failed, {n_fit} fitted "
            f"(of {len(proposed)} published 'Proposed' values); "
            f"{len(rows) - len(proposed)} eCalc/DJI/experiment values shown for reference")


def _plot_section(plots, out):
    if not plots:
        return ""
    lines = ["", "## Curves", "",
             "Thrust-speed and current-speed from a throttle sweep of the FMU (as [1] Figs. 7-8, Problem 2's "
             "settings); V(theta) and Z(theta) over [0, theta_max] with the maxima marked (Problem 4's settings).",
             ""]
    for key, path in plots.items():
        lines += [f"### {key}", "", f"![{key} curves]({Path(os.path.relpath(path, out)).as_posix()})", ""]
    return "\n".join(lines)


def _relative(path):
    path = Path(path).resolve()
    return path.relative_to(ROOT).as_posix() if path.is_relative_to(ROOT) else path.as_posix()


def write_report(rows, out_dir, plots=None, fmu=DEFAULT_FMU):
    """Write validation.md (embedding ``plots``, {vehicle: PNG path}) and validation.csv; their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    md = out / "validation.md"
    md.write_text("# Validation against Shi et al. (2017)\n\n"
                  f"Every 'ours' value comes from driving {Path(fmu).name} ({_relative(fmu)}) with fmpy. "
                  "Errors are relative, or in points and degrees for % and deg. eCalc, DJI and experiment "
                  "rows show how far the model is from other estimates and from reality; they are not "
                  "pass/fail. 'fitted': vehicle.frontal_area was fitted to that value. " + PROPELLER_NOTE + "\n\n"
                  + markdown_table(rows) + "\n\n" + summary(rows) + "\n" + _plot_section(plots or {}, out))
    path_csv = out / "validation.csv"
    path_csv.write_text(csv_text(rows))
    return md, path_csv
