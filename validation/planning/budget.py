"""A flown mission's energy budget: table, JSON and CSV."""
import csv
from pathlib import Path

from ..tables import fixed_width

BUDGET_COLUMNS = ("segment", "action", "start [s]", "duration [s]", "distance [m]", "charge [mAh]",
                  "energy [Wh]", "U_b end [V]", "mean I_b [A]", "peak I_b [A]", "min endurance [min]",
                  "flags (first rose at)")


def budget_rows(result):
    """The budget table's rows as strings."""
    rows = []
    for r in result.segments:
        flags = ", ".join(f"{k} ({t:.1f} s)" for k, t in r.flags.items()) or "-"
        rows.append((r.name, r.action, f"{r.start:.1f}", f"{r.duration:.1f}", f"{r.distance:.1f}",
                     f"{r.charge:.1f}", f"{r.energy:.2f}", f"{r.end_voltage:.2f}", f"{r.mean_current:.2f}",
                     f"{r.peak_current:.2f}", f"{r.min_endurance:.2f}", flags))
    total = result.segments
    rows.append(("total", "", "0.0", f"{sum(r.duration for r in total):.1f}", f"{sum(r.distance for r in total):.1f}",
                 f"{sum(r.charge for r in total):.1f}", f"{sum(r.energy for r in total):.2f}",
                 f"{total[-1].end_voltage:.2f}", "", f"{max(r.peak_current for r in total):.2f}",
                 f"{min(r.min_endurance for r in total):.2f}", ""))
    return rows


def budget_table(result):
    """The mission's budget as a fixed-width table, with the verdict."""
    return (f"Mission: {result.mission.name} (vehicle: {result.mission.vehicle.name})\n"
            + fixed_width(BUDGET_COLUMNS, budget_rows(result)) + f"\n\nVerdict: {result.verdict}")


def budget_json(result):
    """The budget and verdict as a JSON-ready dict."""
    return {"mission": result.mission.name, "vehicle": result.mission.vehicle.name,
            "feasible": result.feasible, "verdict": result.verdict,
            "reserve_left_mAh": result.reserve_left, "endurance_left_min": result.endurance_left,
            "empty_at_s": result.empty_at,
            "segments": [{"name": r.name, "action": r.action, "start_s": r.start, "duration_s": r.duration,
                          "distance_m": r.distance, "charge_mAh": r.charge, "energy_Wh": r.energy,
                          "battery_voltage_end_V": r.end_voltage, "altitude_end_m": r.end_altitude,
                          "mean_battery_current_A": r.mean_current, "peak_battery_current_A": r.peak_current,
                          "min_remaining_endurance_min": r.min_endurance, "pitch_rad": r.pitch,
                          "weight_N": r.weight, "flags_first_rose_s": r.flags, "completed": r.completed}
                         for r in result.segments]}


def write_csv(result, path):
    """Every recorded output, one row per record."""
    names = list(result.records[0])
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(names)
        for r in result.records:
            writer.writerow([repr(float(r[n])) if not isinstance(r[n], bool) else int(r[n]) for n in names])
    return Path(path)
