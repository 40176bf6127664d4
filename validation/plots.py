"""PNG plots of missions and of each vehicle's curves (matplotlib, Agg backend: no display needed). The modules that
draw import this one inside their plotting functions: matplotlib takes a second to import, and most commands draw
nothing."""
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .readers.campaign import flies  # noqa: E402
from .fmu import DEFAULT_FMU  # noqa: E402
from .paper.fmu_problems import flight_sweep, throttle_sweep  # noqa: E402

MISSION_SERIES = (("state_of_charge", "state of charge [1]"), ("battery_voltage", "battery voltage [V]"),
                  ("battery_current", "battery current [A]"),
                  ("duty_cycle", "duty cycle [1]"), ("motor_speed", "motor speed [rpm]"),
                  ("forward_speed", "forward speed [m/s]"), ("remaining_endurance", "remaining endurance [min]"))


def mission_plot(result, path):
    """Time series of a flown mission, segment boundaries marked; returns the PNG's path."""
    t = result.series("time")
    fig, axes = plt.subplots(len(MISSION_SERIES), 1, sharex=True, figsize=(9, 13))
    for ax, (name, label) in zip(axes, MISSION_SERIES):
        ax.plot(t, result.series(name), lw=1.2)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
        for seg in result.segments:
            ax.axvline(seg.start, color="0.6", lw=0.8, ls="--")
    for seg in result.segments:
        axes[0].annotate(seg.name, (seg.start, 1.0), xycoords=("data", "axes fraction"), rotation=90,
                         fontsize=7, va="top", ha="right", color="0.3")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(f"{result.mission.name}: {result.verdict}", fontsize=9)
    return save(fig, path)


def vehicle_curves(vehicle, path, fmu=DEFAULT_FMU, problem4=None, max_pitch=None):
    """Thrust-speed and current-speed curves from a throttle sweep ([1] Figs. 7-8), and V(theta),
    Z(theta) over [0, theta_max] with the maxima marked when ``problem4`` is given."""
    sweep = throttle_sweep(vehicle, np.linspace(0.05, 1.0, 40), fmu)
    ncols = 2 if problem4 is None else 4
    fig, axes = plt.subplots(1, ncols, figsize=(4 * ncols, 3.6))
    axes[0].plot(sweep["motor_speed"], sweep["thrust"])
    axes[0].set(xlabel="motor speed [rpm]", ylabel="thrust of one rotor [N]", title="thrust-speed")
    axes[1].plot(sweep["motor_speed"], sweep["esc_current"])
    axes[1].set(xlabel="motor speed [rpm]", ylabel="ESC input current [A]", title="current-speed")
    if problem4 is not None:
        theta = np.linspace(0.0, max_pitch, 120)
        fl = flight_sweep(vehicle, theta, fmu)
        deg = np.degrees(theta)
        axes[2].plot(deg, fl["speed"])
        axes[2].plot(problem4["max_speed_pitch"], problem4["max_speed"], "o", label=f"V_max {problem4['max_speed']:.2f} m/s")
        axes[2].set(xlabel="pitch [deg]", ylabel="V [m/s]", title="V(theta), eq. (37)")
        axes[3].plot(deg, fl["distance"])
        axes[3].plot(problem4["max_distance_pitch"], problem4["max_distance"], "o",
                     label=f"Z_max {problem4['max_distance']:.0f} m")
        axes[3].set(xlabel="pitch [deg]", ylabel="Z [m]", title="Z(theta), eq. (41)")
        for ax in axes[2:]:
            ax.legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(vehicle.name, fontsize=10)
    return save(fig, path)


def save(fig, path):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def validation_plots(vehicles, results, out_dir, fmu=DEFAULT_FMU):
    """One curves PNG per vehicle under ``out_dir``; {vehicle key: path}."""
    paths = {}
    for key, vehicle in vehicles.items():
        r = results.get(key, {})
        p4 = r if "max_distance" in r else None
        max_pitch = r.get("max_pitch_rad") if p4 else None
        if max_pitch is not None and not math.isfinite(max_pitch):
            p4 = None
        paths[key] = vehicle_curves(vehicle, Path(out_dir) / f"{key}_curves.png", fmu, p4, max_pitch)
    return paths


def parity_plot(rows, path, title):
    """Predicted against measured energy of every flying recording, coloured by payload."""
    flying = [r for r in rows if flies(r["route"])]
    fig, ax = plt.subplots(figsize=(5.5, 5))
    for payload, colour in zip(sorted({r["payload_g"] for r in flying}), ("tab:blue", "tab:orange", "tab:green")):
        group = [r for r in flying if r["payload_g"] == payload]
        ax.scatter([r["measured_energy_Wh"] for r in group], [r["predicted_energy_Wh"] for r in group], s=14,
                   color=colour, label=f"{payload:g} g ({len(group)})", zorder=3)
    top = max(max(r["measured_energy_Wh"], r["predicted_energy_Wh"]) for r in flying) * 1.05
    ax.plot([0, top], [0, top], "k-", lw=0.8, label="measured = predicted")
    ax.fill_between([0, top], [0, 0.9 * top], [0, 1.1 * top], color="0.9", label="within 10 %", zorder=0)
    ax.set(xlim=(0, top), ylim=(0, top), xlabel="measured energy [Wh]", ylabel="predicted energy [Wh]", title=title)
    ax.legend(loc="upper left", fontsize=8)
    return save(fig, path)


def power_plot(replayed, path, title):
    """Measured and predicted power of one recording against time."""
    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(replayed.time, replayed.measured_power, lw=0.8, label="measured U I")
    ax.plot(replayed.time, replayed.predicted_power, lw=1.0, label="predicted (FMU)")
    ax.set(xlabel="time [s]", ylabel="battery power [W]", title=title)
    ax.legend(fontsize=8)
    return save(fig, path)


def propulsion_test_plot(vehicle, path):
    """A test table's points against the fitted curves: C_T and C_P against the speed (the table's own points,
    C_T = T / (rho n^2 D^4) and C_P = 2 pi M / (rho n^2 D^5), M the torque or the motor's from the current, as the
    fit took them), and the lines the FMU flies, held beyond the table's speeds."""
    test = vehicle.propulsion_test
    fit = test["fit"]
    rpm, points = fit["table"]["rpm"], fit["table"]
    low, high = fit["speeds"]
    span = np.array([min(low, rpm.min()) * 0.8, low, high, max(high, rpm.max()) * 1.2])
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    for ax, (name, key) in zip(axes, (("C_T", "thrust_coefficient"), ("C_P", "power_coefficient"))):
        ends = [fit["parameters"][f"propeller.table[{k}].{key}"] for k in (1, 2)]
        errors = [fit["constants"][f"propeller.table[{k}].{key}"][1] for k in (1, 2)]
        ax.scatter(rpm, points[name], s=10, color="tab:blue", label=f"the table ({len(rpm)} points)", zorder=3)
        ax.plot(span, [ends[0], ends[0], ends[1], ends[1]], "k-", lw=1.0, label="fitted: the FMU's table")
        ax.fill_between([low, high], np.subtract(ends, 2 * np.array(errors)), np.add(ends, 2 * np.array(errors)),
                        color="0.85", label="+- 2 standard errors", zorder=0)
        ax.axvspan(span[0], low, color="0.95", zorder=-1)
        ax.axvspan(high, span[-1], color="0.95", zorder=-1)
        title = name if name == "C_T" else f"C_P (from the {fit['power_from']})"
        ax.set(xlabel="speed [rpm]", ylabel=name, title=title)
        ax.legend(fontsize=7)
    fig.suptitle(f"{Path(test['path']).name}: held beyond the table's speeds (shaded)", fontsize=9)
    return save(fig, path)
