"""Answers that never mislead (issue 32): what a new user tried on a 450 mm quadrotor from its datasheets, each answer
now refusing, or saying which value it took and from where.

The vehicle is a typical 450 mm hobby quadrotor (10 x 4.5 in propellers, 920 kv motors, a 3S 5000 mAh pack), written
here: its numbers are a datasheet's, not a published vehicle's, and no test compares them with one.
"""
import io
import json
import re
from contextlib import redirect_stdout

import fmpy
import numpy as np
import pytest

from multicopter import constants, interface, problems
from multicopter.propeller import REFERENCE_INERTIA, rotor_inertia
from validation.__main__ import main, parser
from validation.fmu import ROOT, FmuError, check_fmu2, input_signals, missing_fmu
from validation.readers.catalogues import SweepFileError, load_sweep
from validation.readers.mission_file import MISSIONS, MissionFileError, load_mission
from validation.readers.vehicles import CELL_RESISTANCE_CHARGE, VehicleFileError, load_vehicle, shipped_vehicles
import MulticopterRotors

F450 = """name = "F450"
weight = "1.35 kg"
[vehicle]
rotor_count = 4
[propeller]
diameter = "10 in"
pitch = "4.5 in"
blade_count = 2
[motor]
kv = "920 rpm/V"
max_current = "20 A"
no_load_current = "0.4 A"
no_load_voltage = "10 V"
resistance = "120 mOhm"
[esc]
max_current = "30 A"
resistance = "8 mOhm"
[battery]
capacity = "5000 mAh"
voltage = "11.1 V"
resistance = "20 mOhm"
max_discharge_rate = "25 1/h"
"""
LIMIT = 200  # characters: an error a person reads at once (issue 32)


@pytest.fixture
def f450(tmp_path):
    path = tmp_path / "f450.toml"
    path.write_text(F450)
    return path


def edited(tmp_path, name, old, new):
    path = tmp_path / name
    path.write_text(F450.replace(old, new, 1))
    assert path.read_text() != F450
    return path


def error_of(argv, capsys):
    assert main(argv) == 2
    return capsys.readouterr().err.strip()


# ---- 2. no borrowed frontal area ----------------------------------------------------------------------------------
def test_a_mission_with_cruises_refuses_a_vehicle_without_a_frontal_area(f450, native_fmu):
    from validation.planning.mission import plan

    with pytest.raises(MissionFileError) as refused:
        plan(load_mission(MISSIONS / "survey.toml", str(f450)), native_fmu)
    said = str(refused.value)
    assert "segments 'cruise out', 'cruise back'" in said and "needs vehicle.frontal_area" in said
    assert "f450.toml gives none" in said


def test_a_mission_takes_the_frontal_area_the_file_gives(f450, tmp_path, native_fmu):
    from validation.planning.mission import run_mission

    with_area = edited(tmp_path, "area.toml", "[vehicle]\n", '[vehicle]\nfrontal_area = "300 cm^2"\n')
    result = run_mission(load_mission(MISSIONS / "survey.toml", str(with_area)), native_fmu)
    cruise = [s for s in result.segments if s.action == "cruise"][0]
    # seen 13.63 A with 300 cm2; with the paper vehicle's borrowed 0.1005 m2 it was 18.16 A (issue 32)
    assert 12.0 < cruise.mean_current < 15.0


def test_parameters_leave_out_a_frontal_area_the_file_lacks_and_say_so(f450, native_fmu, capsys):
    assert main(["parameters", str(f450), "--json"]) == 0
    captured = capsys.readouterr()
    values = json.loads(captured.out)
    assert "vehicle.frontal_area" not in values and values["weight"] == pytest.approx(1.35 * constants.G)
    assert "vehicle.frontal_area is left out, the file having none" in captured.err
    assert "defaults taken, the file having none: propeller.downwash_factor = 0.85" in captured.err
    said = error_of(["parameters", str(f450), "--problem", "max_speed", "--fmu", str(native_fmu)], capsys)
    assert "--problem max_speed flies [1] eq. (37), which needs vehicle.frontal_area" in said


def test_a_log_with_an_airspeed_and_no_tilt_needs_the_frontal_area():
    from validation.log_inputs import pitch_from_airspeed
    from validation.readers.log_record import LogError

    with pytest.raises(LogError, match="needs vehicle.frontal_area, and the vehicle file gives none"):
        pitch_from_airspeed(np.array([5.0]), 13.23, {})
    assert pitch_from_airspeed(np.array([5.0]), 13.23, {"vehicle.frontal_area": 0.03})[0] > 0


# ---- 3. a parameter set for the FMU it names, and the rotor's own parameters ---------------------------------------
def test_parameters_for_the_rotor_fmu_are_its_variables_and_fmpy_takes_them(f450, rotors_fmu, capsys):
    assert main(["parameters", str(f450), "--fmu", str(rotors_fmu), "--json"]) == 0
    captured = capsys.readouterr()
    values = json.loads(captured.out)
    names = {v.name for v in MulticopterRotors.VARIABLES}
    assert set(values) <= names and "weight" not in values
    # the 10 in propeller of the reference rotor, its mass not given: the reference's J
    assert values["rotor.inertia"] == pytest.approx(REFERENCE_INERTIA, rel=1e-12)
    assert "rotor.inertia = 0.00011 kg.m2 estimated from the propeller's diameter" in captured.err
    assert "no problem flies" not in captured.err  # the propulsion FMU's settings note is not this FMU's
    start = {**values, **{f"rotor[{k}].throttle": 0.5 for k in range(1, 5)}}
    result = fmpy.simulate_fmu(str(rotors_fmu), start_values=start, stop_time=0.5, output_interval=0.5)
    assert result["rotor[1].speed"][-1] > 0  # fmpy set every value: a name it did not know would have raised
    said = error_of(["parameters", str(f450), "--fmu", str(rotors_fmu), "--problem", "hover"], capsys)
    assert "--problem hover: a problem flies MulticopterPropulsion's inputs" in said


def test_a_vehicle_file_gives_the_rotors_inertia_and_directions(tmp_path, rotors_fmu):
    from validation.ssp.writer import write_ssv

    path = edited(tmp_path, "rotor.toml", "[propeller]\n",
                  '[rotor]\ninertia = "1.5e-4 kg m^2"\ndirections = [1, -1, 1, -1]\n[propeller]\n')
    vehicle = load_vehicle(path)
    own = vehicle.rotor_parameters()
    assert own["rotor.inertia"] == pytest.approx(1.5e-4, rel=1e-12)
    assert [own[f"rotor[{k}].direction"] for k in range(1, 5)] == [1, -1, 1, -1]  # the default's, reversed
    assert vehicle.rotor_notes() == []
    ssv = write_ssv(vehicle, tmp_path / "rotor.ssv", rotors=True).read_text()
    assert 'name="rotor.inertia"' in ssv and 'name="weight"' not in ssv and 'name="rotor[2].direction"' in ssv
    bad = edited(tmp_path, "bad.toml", "[propeller]\n", "[rotor]\ndirections = [1, 0]\ninertai = 1e-4\n[propeller]\n")
    with pytest.raises(VehicleFileError) as refused:
        load_vehicle(bad)
    assert "[rotor] directions = [1, 0]: allowed a list of 1" in str(refused.value)
    assert "[rotor] inertai: no such parameter (did you mean inertia?)" in str(refused.value)


def test_the_rotor_inertia_scales_from_the_reference_rotor():
    assert rotor_inertia(0.254) == pytest.approx(REFERENCE_INERTIA, rel=1e-15)  # MulticopterRotors.INERTIA's rotor
    # a slender rod: J = m D^2 / 12 scales with the mass and the square of the diameter
    assert rotor_inertia(0.254, 0.010) == pytest.approx(REFERENCE_INERTIA / 2, rel=1e-12)
    assert rotor_inertia(0.508, 0.020) == pytest.approx(4 * REFERENCE_INERTIA, rel=1e-12)
    assert rotor_inertia(0.508) == pytest.approx(32 * REFERENCE_INERTIA, rel=1e-12)  # the mass as D^3: J as D^5


def test_the_propellers_mass_gives_the_inertia(tmp_path):
    path = edited(tmp_path, "light.toml", "blade_count = 2\n", 'blade_count = 2\nmass = "12 g"\n')
    vehicle = load_vehicle(path)
    assert vehicle.rotor_parameters()["rotor.inertia"] == pytest.approx(REFERENCE_INERTIA * 12 / 20, rel=1e-12)
    assert "from the propeller's diameter and mass ([propeller] mass)" in vehicle.rotor_notes()[0]


# ---- 4. one propeller model per vehicle -----------------------------------------------------------------------------
def test_the_sweep_flies_the_base_vehicles_propeller_model(f450, tmp_path):
    from validation.design.sweep import evaluate, propeller_model_line

    (tmp_path / "props.csv").write_text("name,mass,diameter,pitch,blade_count\nAPC 10x4.5,0,0.254,0.1143,2\n")
    path = tmp_path / "sweep.toml"
    path.write_text(f'name = "one"\nbase = "{f450}"\nframe_mass = 1.35\npayload = [0.0]\n'  # the F450's weight
                    '[catalogues]\npropeller = "props.csv"\n')
    sweep = load_sweep(path)
    vehicle = load_vehicle(f450)
    design = evaluate(sweep, 0, 1)
    # the same propeller, motor, ESC and pack at the same weight: the sweep's answer is problems' (the database
    # model, the f450 file's default); issue 32 saw 17.21 min in the sweep against 18.19 min in problems
    weight = float(design["weight"][0])
    ours = problems.all_problems(problems.Model(vehicle.all_parameters()), weight)
    for name in ("hover_endurance", "full_throttle_battery_current", "max_load"):
        assert design[name][0] == pytest.approx(float(ours[name]), rel=1e-12), name
    assert propeller_model_line(sweep).startswith("propeller model: database-calibrated")
    # a row's own model
    (tmp_path / "props.csv").write_text("name,mass,diameter,pitch,blade_count,model\nA,0,0.254,0.1143,2,paper\n"
                                        "B,0,0.254,0.1143,2,\n")
    sweep = load_sweep(path)
    assert sweep.catalogues["propeller"].models == ("paper", "database")
    line = propeller_model_line(sweep)
    assert "A: [1] eq. (6) from the geometry" in line and "B: database-calibrated" in line
    paper = problems.all_problems(problems.Model({**vehicle.all_parameters(), **{
        k: interface.BY_NAME[k].start for k in vehicle.model_values}}), weight)
    assert evaluate(sweep, 0, 2)["hover_endurance"][0] == pytest.approx(float(paper["hover_endurance"]), rel=1e-12)
    (tmp_path / "props.csv").write_text("name,mass,diameter,pitch,blade_count,model\nA,0,0.254,0.1143,2,apcx\n")
    with pytest.raises(SweepFileError, match=r"row 2 \(A\): model = 'apcx': allowed paper, database"):
        load_sweep(path)


def test_a_measured_base_flies_other_propellers_with_the_database_model(tmp_path):
    (tmp_path / "props.csv").write_text("name,mass,diameter,pitch,blade_count\nAPC 10x4.5,0,0.254,0.1143,2\n")
    path = tmp_path / "sweep.toml"
    base = ROOT / "validation" / "vehicles" / "measured" / "table2_mas10x5.toml"
    path.write_text(f'name = "m"\nbase = "{base}"\n[catalogues]\npropeller = "props.csv"\n')
    sweep = load_sweep(path)
    assert sweep.catalogues["propeller"].models == ("database",)
    assert sweep.catalogues["propeller"].parameters["propeller.table_points"][0] == 0  # the table stays the base's


def test_the_paper_vehicles_sweep_is_unchanged():
    sweep = load_sweep(ROOT / "validation" / "sweeps" / "quad_candidates.toml")
    assert set(sweep.catalogues["propeller"].models) == {"paper"}  # table2 flies [1] eq. (6): its figures as before


# ---- 5. errors a person can act on ----------------------------------------------------------------------------------
@pytest.mark.parametrize("old, new, says", [
    ("diameter = ", "diamter = ", "[propeller] diamter: no such parameter (did you mean diameter?)"),
    ('weight = "1.35 kg"', 'mass = "1.35 kg"', 'mass: not a key of a vehicle file: the take-off mass goes in weight '
                                                '(weight = "1.35 kg")'),
    ("[motor]", "[motr]", "[motr]: no such table (did you mean motor?)"),
    ("kv = ", "kvv = ", "[motor] kvv: no such parameter (did you mean kv?)"),
])
def test_a_misspelled_key_is_one_short_line_with_the_nearest_key(tmp_path, capsys, old, new, says):
    said = error_of(["problems", str(edited(tmp_path, "typo.toml", old, new))], capsys)
    assert says in said and len(said.replace(str(tmp_path), "")) < LIMIT, said
    assert "missing manufacturer spec" not in said  # the misspelled spec is not missing as well


@pytest.mark.parametrize("command, says", [
    (["mission", "{f450}"], "a vehicle file, not a mission file: give it as `--vehicle f450.toml` with a mission file"),
    (["sweep", "{f450}"], 'a vehicle file, not a sweep file: a sweep names it as base = "f450.toml"'),
    (["problems", str(MISSIONS / "survey.toml")], "a mission file, not a vehicle file: fly it with `multicopter "
                                                   "mission survey.toml`"),
])
def test_a_file_given_where_another_kind_goes_names_the_command_it_fits(f450, capsys, command, says):
    said = error_of([c.format(f450=f450) for c in command], capsys)
    assert says in said and len(said.replace(str(f450.parent), "").replace(str(MISSIONS), "")) < LIMIT, said


# ---- 6. the defaults note lists what was taken ----------------------------------------------------------------------
def test_the_defaults_note_leaves_out_what_a_command_line_option_set(native_fmu, capsys):
    assert main(["problems", "table2", "--fmu", str(native_fmu), "--json", "--state-of-charge", "1"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert "battery.discharge_curve" not in out["defaults"] and "battery.initial_state_of_charge" not in out["defaults"]
    assert out["defaults"] == {"battery.cell_count": 3}  # what the file and the options leave is still said
    assert main(["problems", "table2", "--fmu", str(native_fmu), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["defaults"]["battery.discharge_curve"] is False


# ---- 7. warnings reach the host; which FMU a command needs ---------------------------------------------------------
@pytest.mark.parametrize("which", ["native_fmu", "fmi3_fmu", "rotors_fmu"])
def test_a_clamped_input_is_logged_with_debug_logging_off(request, which):
    fmu = request.getfixturevalue(which)
    logged = []
    name = "rotor[1].throttle" if which == "rotors_fmu" else "throttle"
    fmpy.simulate_fmu(str(fmu), start_values={name: 1.5, **({} if which == "rotors_fmu" else {"trim": False})},
                      stop_time=0.1, output_interval=0.1, debug_logging=False,
                      logger=lambda *args: logged.append(args[-1].decode() if isinstance(args[-1], bytes) else args[-1]))
    assert any(f"{name} = 1.5 is out of range [0, 1]: clamped to 1" in str(m) for m in logged), logged


def test_a_command_given_the_rotor_fmu_names_the_fmu_it_drives(rotors_fmu, capsys):
    with pytest.raises(FmuError, match="is MulticopterRotors: this command drives MulticopterPropulsion, "
                                       r"build/native/MulticopterPropulsion.fmu \(`make native`\)"):
        check_fmu2(rotors_fmu)
    said = error_of(["problems", "table2", "--fmu", str(rotors_fmu)], capsys)
    assert "is MulticopterRotors: this command drives MulticopterPropulsion" in said and "weight" not in said


def test_a_missing_fmu_names_the_make_target_that_builds_it():
    assert missing_fmu(ROOT / "build" / "native" / "MulticopterPropulsion.fmu") == \
        "no FMU at build/native/MulticopterPropulsion.fmu: build it with `make native`"
    assert missing_fmu(ROOT / "build" / "MulticopterPropulsion.fmu").endswith("`make fmu`")
    assert missing_fmu(ROOT / "build" / "fmi3" / "MulticopterRotors.fmu").endswith("`make rotors`")
    assert "give --fmu an FMU that exists" in missing_fmu("/nowhere/x.fmu")


# ---- 8. fmpy is given every input ------------------------------------------------------------------------------------
def test_fmpy_runs_the_rotors_with_some_inputs_and_says_nothing_of_the_rest(rotors_fmu, capfd):
    times = np.array([0.0, 0.05, 0.1])
    signals = np.zeros(3, dtype=[("time", float)] + [(f"rotor[{k}].throttle", float) for k in range(1, 5)])
    signals["time"] = times
    for k in range(1, 5):
        signals[f"rotor[{k}].throttle"] = 0.6
    full = input_signals(rotors_fmu, signals)
    assert len(full.dtype.names) == 1 + 3 * constants.ROTORS  # time, and the 24 inputs
    assert np.all(full["rotor[5].throttle"] == 0) and np.all(full["rotor[1].edgewise_speed"] == 0)
    capfd.readouterr()
    result = fmpy.simulate_fmu(str(rotors_fmu), fmi_type="ModelExchange", input=full, stop_time=0.1)
    assert "missing input" not in capfd.readouterr().out
    assert result["rotor[1].speed"][-1] > 0
    fmpy.simulate_fmu(str(rotors_fmu), fmi_type="ModelExchange", input=signals, stop_time=0.1)
    # fmpy's own, for the inputs the array lacks: 3 per rotor for 8 rotors, less the 4 throttles given
    assert capfd.readouterr().out.count("missing input") == 3 * constants.ROTORS - 4


def test_the_reference_run_gives_fmpy_every_input(native_fmu, tmp_path, capfd):
    from validation import delivery

    fmu = tmp_path / native_fmu.name
    fmu.write_bytes(native_fmu.read_bytes())
    capfd.readouterr()
    delivery.write(fmu)
    assert "missing input" not in capfd.readouterr().out


# ---- 9. the help shows paths in the project -------------------------------------------------------------------------
def test_help_shows_the_default_fmu_relative_to_the_project():
    out = io.StringIO()
    with redirect_stdout(out), pytest.raises(SystemExit):
        parser().parse_args(["problems", "--help"])
    text = re.sub(r"\s+", " ", out.getvalue())
    assert "default: build/MulticopterPropulsion.fmu, in the project" in text and str(ROOT) not in text


def test_the_readme_says_how_long_each_command_takes():
    from conftest import README

    for command in ("make validate", "make test"):
        assert re.search(rf"\| `{command}` \| \d+\.\d( to \d+\.\d)? min", README), command
    assert "2-core machine" in README


# ---- 10. a typical pack resistance; the parts' masses --------------------------------------------------------------
def test_the_typical_cell_resistance_is_the_papers_packs():
    """CELL_RESISTANCE_CHARGE is the median of R_b / n_s * C_b over the paper's hobby packs (the shipped vehicles of
    Tables II, VI and X; the DJI packs, with their wiring and electronics, are left out)."""
    paper = [v for k, v in shipped_vehicles().items() if k in ("table2", "test1", "test2", "vehicle1", "vehicle2",
                                                                "vehicle3")]
    each = [v.parameters["battery.resistance"] / v.parameters["battery.cell_count"]
            * v.parameters["battery.capacity"] / 1000 for v in paper]
    assert CELL_RESISTANCE_CHARGE == pytest.approx(float(np.median(each)), rel=0.01)  # stated to 3 digits
    assert 0.010 < min(each) and max(each) < 0.022


def test_a_file_without_the_pack_resistance_is_told_a_typical_one(tmp_path, capsys):
    said = error_of(["problems", str(edited(tmp_path, "nores.toml", 'resistance = "20 mOhm"\n', ""))], capsys)
    # 3 cells x 15.5 mOhm.Ah / 5 Ah
    assert 'a 3S 5000 mAh LiPo has about 9.2 mOhm, resistance = "9.2 mOhm"' in said, said
    assert len(said.replace(str(tmp_path), "")) < LIMIT


PARTS = {"[vehicle]\n": '[vehicle]\nframe_mass = "600 g"\n', "blade_count = 2\n": 'blade_count = 2\nmass = "12 g"\n',
         'resistance = "120 mOhm"\n': 'resistance = "120 mOhm"\nmass = "55 g"\n',
         'resistance = "8 mOhm"\n': 'resistance = "8 mOhm"\nmass = "25 g"\n',
         'max_discharge_rate = "25 1/h"\n': 'max_discharge_rate = "25 1/h"\nmass = "400 g"\n'}


def with_parts(tmp_path, weight):
    text = F450.replace('weight = "1.35 kg"\n', weight)
    for old, new in PARTS.items():
        text = text.replace(old, new)
    path = tmp_path / "parts.toml"
    path.write_text(text)
    return path


def test_the_parts_masses_sum_to_the_weight_when_it_is_left_out(tmp_path, native_fmu, capsys):
    vehicle = load_vehicle(with_parts(tmp_path, ""))
    total = 0.600 + 4 * (0.012 + 0.055 + 0.025) + 0.400  # kg
    assert vehicle.weight == pytest.approx(total * constants.G, rel=1e-12)
    assert vehicle.weighed.startswith("weight 1.368 kg, summed from the parts' masses")
    assert main(["problems", str(with_parts(tmp_path, "")), "--fmu", str(native_fmu)]) == 0
    assert "NOTE: weight 1.368 kg, summed from the parts' masses" in capsys.readouterr().out


def test_a_weight_the_parts_contradict_is_flown_with_a_warning(tmp_path):
    vehicle = load_vehicle(with_parts(tmp_path, 'weight = "1.2 kg"\n'))
    assert vehicle.weight == pytest.approx(1.2 * constants.G)
    assert any("weight = 1.2 kg but the parts' masses sum to 1.368 kg" in w for w in vehicle.warnings)
    assert not load_vehicle(with_parts(tmp_path, 'weight = "1.37 kg"\n')).warnings  # within 1 %


def test_parts_without_a_weight_must_all_be_given(tmp_path):
    path = with_parts(tmp_path, "")
    path.write_text(path.read_text().replace('mass = "25 g"\n', ""))
    with pytest.raises(VehicleFileError, match=r"missing manufacturer spec: weight \(or the parts' masses: \[esc\] "
                                               r"mass\)"):
        load_vehicle(path)


# ---- 12. make docs leaves what agrees ------------------------------------------------------------------------------
def test_make_docs_leaves_a_block_that_agrees_to_its_last_digit(tmp_path):
    from validation.dev import readme
    from validation.dev.docs import write_blocks

    path = tmp_path / "doc.md"
    text = "intro\n" + readme.BEGIN.format("x") + "error 0.0064 and 12.3 %\n" + readme.END.format("x") + "\n"
    path.write_text(text)
    assert write_blocks({"x": "error 0.0065 and 12.3 %\n"}, [path]) == ([], {"x"})  # one unit: as it is
    assert path.read_text() == text
    assert write_blocks({"x": "error 0.0066 and 12.3 %\n"}, [path]) == (["x"], {"x"})  # two units: rewritten
    assert "error 0.0066" in path.read_text()


def test_problem_4_of_a_sweep_needs_the_base_vehicles_frontal_area(f450, tmp_path, capsys):
    path = tmp_path / "sweep.toml"
    path.write_text(f'name = "one"\nbase = "{f450}"\nframe_mass = 1.35\n')
    said = error_of(["sweep", str(path), "--problem4"], capsys)
    assert "--problem4 flies [1] eq. (37), which needs vehicle.frontal_area: the base vehicle f450.toml" in said


def test_a_mission_says_the_defaults_its_vehicle_took(tmp_path, native_fmu, capsys):
    with_area = edited(tmp_path, "area.toml", "[vehicle]\n", '[vehicle]\nfrontal_area = "300 cm^2"\n')
    assert main(["mission", str(MISSIONS / "survey.toml"), "--vehicle", str(with_area), "--fmu", str(native_fmu)]) == 0
    out = capsys.readouterr().out
    assert "NOTE: defaults taken, the file having none: propeller.downwash_factor = 0.85" in out
    assert main(["mission", str(MISSIONS / "survey.toml"), "--vehicle", str(with_area), "--fmu", str(native_fmu),
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["defaults"]["battery.reserve_fraction"] == 0.2
