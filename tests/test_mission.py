"""Missions flown through the FMU: consistency with Problems 1 and 4, the energy budget, files, CLI."""
import json
import math

import numpy as np
import pytest

from multicopter import interface
from validation.dev import bench
from validation.paper import fmu_problems
from validation.__main__ import main
from validation.planning.mission import run_mission
from validation.readers.mission_file import MISSIONS, MissionFileError, load_mission, mission_from_dict
from validation.readers.vehicles import load_vehicle


def mission(*segments, vehicle="table2", **extra):
    return mission_from_dict({"name": "test", "vehicle": vehicle, "segment": list(segments), **extra})


@pytest.fixture(scope="module")
def flown(fmu):
    return {m: run_mission(load_mission(MISSIONS / f"{m}.toml"), fmu) for m in ("survey", "delivery", "infeasible")}


@pytest.mark.parametrize("step", [1.0, 0.25])
def test_hover_until_reserve_lasts_the_problem_1_endurance(fmu, step):
    r = run_mission(mission({"action": "hover", "until": "reserve"}), fmu, step=step)
    expected = fmu_problems.hover(load_vehicle("table2"), fmu)["hover_endurance"] * 60  # [s], Table II: 15.8 min
    assert 0 <= r.segments[0].duration - expected < step


def test_cruise_until_reserve_covers_z_of_problem_4(fmu):
    pitch = 0.4
    r = run_mission(mission({"action": "cruise", "pitch": pitch, "until": "reserve"}), fmu, step=1.0)
    z = fmu_problems.flight_sweep(load_vehicle("table2"), [pitch], fmu)["distance"][0]  # [1] eq. (41)
    v = r.records[0]["forward_speed"]
    assert 0 <= r.segments[0].distance - z < v * 1.0


def test_charge_used_is_the_integral_of_the_recorded_current(flown):
    for r in flown.values():
        t, current = r.series("time"), r.series("battery_current")
        integral = np.sum(np.diff(t) * (current[1:] + current[:-1]) / 2) / 3.6  # trapezoid [mAh]
        used = r.records[0]["remaining_capacity"] - r.records[-1]["remaining_capacity"]
        assert integral == pytest.approx(used, rel=1e-3)
        assert sum(s.charge for s in r.segments) == pytest.approx(used, rel=1e-9)


def test_payload_drop_raises_the_remaining_endurance_at_once(flown):
    r = flown["delivery"]
    drop = next(i for i, s in enumerate(r.segments) if s.action == "payload")
    i = next(k for k, rec in enumerate(r.records) if rec["segment"] == drop)
    before, after = r.records[i - 1], r.records[i]
    assert after["time"] == before["time"]
    assert after["remaining_endurance"] > before["remaining_endurance"]
    assert r.segments[drop].weight == pytest.approx(14.7)


def test_a_heavier_vehicle_never_flies_longer(fmu):
    durations = [run_mission(mission({"action": "hover", "until": "reserve", "weight_change": dw}), fmu,
                             step=1.0).segments[0].duration for dw in (-3.0, 0.0, 2.0, 5.0)]
    assert all(b < a for a, b in zip(durations, durations[1:]))


def test_cruise_at_a_speed_flies_that_speed(flown):
    seg = flown["survey"].segments[1]
    assert seg.distance == pytest.approx(1500.0, rel=1e-12)
    assert seg.duration == pytest.approx(1500.0 / 8.0, rel=1e-9)
    rec = next(r for r in flown["survey"].records if r["segment"] == 1)
    assert rec["forward_speed"] == pytest.approx(8.0, rel=1e-9)


def test_example_missions_verdicts(flown):
    assert flown["survey"].feasible and flown["delivery"].feasible
    assert flown["survey"].verdict.startswith("feasible with ") and "mAh left above the" in flown["survey"].verdict
    bad = flown["infeasible"]
    assert not bad.feasible
    assert "the reserve is reached in segment 'cruise out'" in bad.verdict
    # the battery empties in the last leg: the run stops there cleanly, the charge at zero
    assert bad.empty_at is not None and bad.records[-1]["remaining_capacity"] == 0.0
    assert bad.records[-1]["time"] == pytest.approx(bad.empty_at)
    assert not bad.segments[-1].completed
    # the reserve first rose in 'cruise out': 4000 mAh usable at 23.73 A (9 m/s) lasts 4000 * 3.6 / 23.73
    # = 606.8 s, seen at the next 1 s record
    current = bad.segments[0].mean_current
    assert bad.segments[0].flags["reserve_reached"] == pytest.approx(4000 * 3.6 / current, abs=1.0)


def test_budget_energy_and_currents(flown):
    seg = flown["survey"].segments[0]  # a 30 s hover at 15.27 A (Table II: 15.2 A)
    assert seg.mean_current == pytest.approx(seg.peak_current, rel=1e-12)
    assert seg.charge == pytest.approx(seg.mean_current * 30 / 3.6, rel=1e-9)
    assert seg.energy == pytest.approx(12.0 * seg.charge / 1000, rel=1e-12)  # U_b = 12 V


def test_altitude_per_segment(fmu):
    r = run_mission(mission({"action": "hover", "duration": 10.0},
                            {"action": "hover", "duration": 10.0, "altitude": 2500.0}), fmu)
    assert r.segments[1].mean_current > r.segments[0].mean_current  # thinner air


@pytest.mark.parametrize("segment, message", [
    ({"action": "fly", "duration": 10}, r"segment 1: action = 'fly': allowed 'hover', 'climb', 'cruise', 'payload'"),
    ({"action": "hover"}, "give exactly one of duration"),
    ({"action": "hover", "duration": -5}, r"duration = -5: allowed a number > 0 s"),
    ({"action": "cruise", "duration": 5}, "a cruise needs exactly one of speed"),
    ({"action": "cruise", "speed": 5, "pitch": 0.2, "duration": 5}, "a cruise needs exactly one of speed"),
    ({"action": "hover", "until": "empty"}, r"until = 'empty': allowed 'reserve'"),
    ({"action": "payload"}, "a payload segment needs weight_change"),
    ({"name": "x", "action": "hover", "duration": 1, "sped": 3}, r"segment 1 \('x'\): unknown field\(s\) sped"),
])
def test_bad_mission_names_segment_and_field(segment, message):
    with pytest.raises(MissionFileError, match=message):
        mission(segment)


def test_mission_parameters_must_be_fmu_parameters():
    with pytest.raises(MissionFileError, match=r"\[parameters\] \[battery\] capacty: no such parameter.*"
                                               r"did you mean capacity"):
        mission({"action": "hover", "duration": 1}, parameters={"battery.capacty": 6000.0})


def test_bad_mission_lists_every_problem():
    with pytest.raises(MissionFileError) as err:
        mission({"action": "hover"}, {"action": "cruise", "speed": -1, "duration": 1}, step=0)
    text = str(err.value)
    assert "segment 1" in text and "segment 2" in text and "step = 0" in text


def test_unreachable_speed_is_refused_before_flying(fmu):
    m = mission({"action": "hover", "duration": 5}, {"name": "dash", "action": "cruise", "speed": 30.0,
                                                      "duration": 5})
    with pytest.raises(MissionFileError, match=r"segment 'dash': speed = 30 m/s: allowed up to V\(theta_max\) = 11.2"):
        run_mission(m, fmu)


def test_weight_below_zero_is_refused(fmu):
    m = mission({"action": "payload", "weight_change": -20.0}, {"action": "hover", "duration": 5})
    with pytest.raises(MissionFileError, match="leaves weight = -5.3 N: allowed > 0"):
        run_mission(m, fmu)


def test_cli_mission(fmu, tmp_path, capsys):
    out_csv = tmp_path / "survey.csv"
    assert main(["mission", str(MISSIONS / "survey.toml"), "--fmu", str(fmu), "--plot", "--csv", str(out_csv),
                 "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "hover on station" in text and "Verdict: feasible with " in text
    assert (tmp_path / "plots" / "mission_survey.png").read_bytes()[:4] == b"\x89PNG"
    header, *rows = out_csv.read_text().splitlines()
    assert header.startswith("time,segment,motor_speed") and len(rows) > 600
    assert main(["mission", str(MISSIONS / "infeasible.toml"), "--fmu", str(fmu), "--json", "--check"]) == 1
    assert json.loads(capsys.readouterr().out)["feasible"] is False


def test_cli_mission_step_option(fmu, capsys):
    assert main(["mission", str(MISSIONS / "delivery.toml"), "--fmu", str(fmu), "--step", "5", "--json"]) == 0
    coarse = json.loads(capsys.readouterr().out)
    assert coarse["segments"][1]["distance_m"] == pytest.approx(1200.0)


def test_cli_bad_mission_file(fmu, tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('vehicle = "table2"\n[[segment]]\naction = "hover"\n')
    assert main(["mission", str(bad), "--fmu", str(fmu)]) == 2
    assert "give exactly one of duration" in capsys.readouterr().err


def test_validation_plots(fmu, tmp_path):
    from validation.plots import validation_plots

    v = load_vehicle("table2")
    results = fmu_problems.all_problems(v, fmu)
    paths = validation_plots({"table2": v}, {"table2": results}, tmp_path, fmu)
    assert paths["table2"].read_bytes()[:4] == b"\x89PNG"


def test_bench_drives_both_fmus_the_same_way(fmu, tmp_path):
    from validation.fmu import PropulsionFmu

    trivial = bench.build_trivial(tmp_path)
    with PropulsionFmu({}, trivial) as t, PropulsionFmu({"weight": 14.7}, fmu) as p:
        assert len(t.outputs) == len(p.outputs) == len(interface.OUTPUTS)
        assert bench.drive(t, ((1.0, 0.0),)) == bench.drive(p, ((1.0, 0.0),)) == 10
        assert p.get(["remaining_capacity"])["remaining_capacity"] < 5000.0
        assert math.isfinite(p.get(["battery_current"])["battery_current"])


def test_unreadable_mission_file_names_the_file(tmp_path):
    broken = tmp_path / "broken.toml"
    broken.write_text("name = \n")
    with pytest.raises(MissionFileError, match="broken.toml: "):
        load_mission(broken)
    with pytest.raises(MissionFileError, match="vehicle: .*nosuch.toml"):
        mission_from_dict({"vehicle": "nosuch", "segment": [{"action": "hover", "duration": 1}]})


def test_readme_shows_the_survey_budget_of_this_code(flown):
    from validation.dev import docs, readme

    stale = readme.stale({"survey-budget": docs.budget_block(flown["survey"])})
    assert stale is None, stale


def test_readme_shows_the_inspection_budget_of_this_code(fmu):
    from validation.dev import docs, readme

    stale = readme.stale({"inspection-budget": docs.budget_block(run_mission(load_mission(MISSIONS / "inspection.toml"),
                                                                           fmu))})
    assert stale is None, stale
