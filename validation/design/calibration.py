"""The propeller calibration's report: leave-one-out tables, the pooled figures, and its plots."""
import numpy as np

from ..tables import fixed_width, markdown
from ..readers import propeller_data
from ..readers.propeller_data import INCH
from .propellers import BAND, pooled

REPORT_COLUMNS = ("family", "name", "propellers", "points", "generic C_T mean", "worst", "generic C_P mean",
                  "worst", "calibrated C_T mean", "worst", "calibrated C_P mean", "worst")


def report_rows(reports, band=None):
    """Rows of the leave-one-out table (|error| in %), one per family and the pooled row of all."""
    def cells(figures):
        return tuple(f"{100 * x:.1f}" for x in figures)

    rows = []
    for r in reports:
        rpm = r.held_out["generic"][0]  # the same points at every level
        points = int(np.sum((rpm >= band[0]) & (rpm <= band[1]))) if band else len(rpm)
        rows.append((r.family, r.name, str(r.propellers), str(points), *cells(r.figures("generic", band)),
                     *cells(r.figures("calibrated", band))))
    total = pooled(reports, "generic", band)
    rpm = np.concatenate([r.held_out["generic"][0] for r in reports])
    points = int(np.sum((rpm >= band[0]) & (rpm <= band[1]))) if band else len(rpm)
    rows.append(("all", "every family above", str(sum(r.propellers for r in reports)), str(points),
                 *cells(total), *cells(pooled(reports, "calibrated", band))))
    return rows


def summary_lines(reports):
    """The pooled figures of the three levels, in the band and over all points."""
    lines = []
    for level, label in (("generic", "generic model ([1]'s nominal constants)"),
                         ("paper_constants", "[1]'s constants fitted per family"),
                         ("calibrated", "and a Reynolds factor (calibrated)")):
        band, every = pooled(reports, level, BAND), pooled(reports, level)
        lines.append(f"{label}: mean |C_T error| {100 * band[0]:.1f} %, |C_P error| {100 * band[2]:.1f} % in "
                     f"{BAND[0]:g}-{BAND[1]:g} rpm ({100 * every[0]:.1f} %, {100 * every[2]:.1f} % over all points)")
    return lines


def calibration_plot(reports, path):
    """Predicted (left out) against measured C_T and C_P, calibrated and generic; the PNG."""
    from ..plots import plt, save

    fig, axes = plt.subplots(1, 2, figsize=(11, 5))
    for r in reports:
        _, ct, pct, cp, pcp = r.held_out["calibrated"]
        _, _, gct, _, gcp = r.held_out["generic"]
        for ax, measured, mine, theirs in ((axes[0], ct, pct, gct), (axes[1], cp, pcp, gcp)):
            ax.plot(measured, theirs, ".", color="0.75", ms=2)
            ax.plot(measured, mine, ".", color="C0", ms=2)
    for ax, name in zip(axes, ("C_T", "C_P")):
        top = ax.get_xlim()[1]
        ax.plot([0, top], [0, top], "k-", lw=0.8)
        ax.set(xlabel=f"measured {name}", ylabel=f"predicted {name}", title=f"{name}, each propeller left out")
        ax.plot([], [], ".", color="C0", label="calibrated per family")
        ax.plot([], [], ".", color="0.75", label="generic model")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    return save(fig, path)



def constant_rows(reports):
    """One row per family: each constant of the whole family's fit with its standard error ("fixed": not
    determined by the data, held at [1]'s value; "bound": held at its bound)."""
    def cell(r, k):
        if k in r.fit.fixed:
            return f"{propeller_data.PAPER[k]:.4g} fixed"
        error = r.fit.errors[k]
        return f"{r.constants[k]:.4g} bound" if error != error else f"{r.constants[k]:.4g} +- {error:.2g}"
    return [(r.family, *(cell(r, k) for k in propeller_data.FITTED)) for r in reports]


CONSTANT_COLUMNS = ("family", *propeller_data.FITTED)


def text(reports):
    """The report for the terminal: the table in the speed band and over all points, the pooled figures, then the
    constants with their standard errors."""
    parts = [f"leave-one-out |error| [%], each propeller predicted by its family's fit without it, {label}:\n"
             + fixed_width(REPORT_COLUMNS, report_rows(reports, band)) + "\n" for band, label in _BANDS]
    return ("\n".join(parts) + "\n" + "\n".join(summary_lines(reports)) + "\n\n"
            + CONSTANTS_NOTE + ":\n" + fixed_width(CONSTANT_COLUMNS, constant_rows(reports)))


def database_line(report):
    """The database model's figures: leave-family-out mean |error| in the band, the generic model's beside them."""
    ct, _, cp, _ = report.figures("calibrated", BAND)
    gct, _, gcp, _ = report.figures("generic", BAND)
    return (f"database model (one set of constants for {report.name}, {report.propellers} propellers, the default "
            f"of a vehicle file that names no propeller model): whole families left out, mean |error| "
            f"{BAND[0]:g}-{BAND[1]:g} rpm C_T {100 * ct:.1f} %, C_P {100 * cp:.1f} % (the generic [1] eq. (6): "
            f"{100 * gct:.1f} %, {100 * gcp:.1f} %)")


CONSTANTS_NOTE = ("each family's constants +- their standard errors (from the Jacobian; fixed: the data do not "
                  "determine it, [1]'s value kept; bound: held at its bound)")


def write_report(reports, out):
    """calibration.md and plots/calibration.png under the folder ``out``; their paths."""
    from pathlib import Path

    out = Path(out)
    plot = calibration_plot(reports, out / "plots" / "calibration.png")
    md = out / "calibration.md"
    md.write_text("# The propeller model calibrated on the UIUC static database\n\n" + "\n\n".join(
        f"Leave-one-out |error| [%], {label}:\n\n" + markdown(REPORT_COLUMNS, report_rows(reports, band))
        for band, label in _BANDS)
        + "\n\n" + "\n".join(f"- {line}" for line in summary_lines(reports))
        + f"\n\nThe constants, {CONSTANTS_NOTE[12:]}:\n\n" + markdown(CONSTANT_COLUMNS, constant_rows(reports))
        + f"\n\n![predicted against measured](plots/{plot.name})\n")
    return md, plot


_BANDS = ((BAND, f"{BAND[0]:g}-{BAND[1]:g} rpm"), (None, "all points"))


def propeller_plot(family, diameter_in, pitch_in, blades, rpm, path):
    """C_T and C_P against rpm of a propeller of a calibrated family: the calibrated and the generic model, and
    the family's measured points of that propeller; the PNG."""
    from ..plots import plt, save

    d, h = diameter_in * INCH, pitch_in * INCH
    speeds = np.linspace(min(list(rpm) + [2000]), max(list(rpm) + [8000]), 100)
    ours = propeller_data.predict(propeller_data.family_constants(family), d, h, blades, speeds)
    generic = propeller_data.predict({}, d, h, blades, speeds)
    database, _ = propeller_data.load_database()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, k, name in ((axes[0], 0, "C_T"), (axes[1], 1, "C_P")):
        ax.plot(speeds, ours[k], label=f"calibrated ({family})")
        ax.plot(speeds, generic[k], "--", label="generic model")
        for p in database.get(family, []):
            if (p.diameter_in, p.pitch_in, p.blades) == (diameter_in, pitch_in, blades):
                ax.plot(p.rpm, p.ct if k == 0 else p.cp, "o", ms=3, label="measured (UIUC)")
        ax.set(xlabel="rpm", ylabel=name, title=f"{diameter_in:g}x{pitch_in:g} {name}")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return save(fig, path)
