"""What ships beside each FMU (validation/delivery.py, from its folder fmu_src/<model>/): <model>_README.md, the
reference run, its inputs and options."""
import json
import shutil

import pytest
from fmpy import simulate_fmu

from fmu_build.folders import described
from multicopter import interface, problems
from validation import delivery
from validation.dev.interop import compare, read_csv

FMUS = {"native_fmu": "MulticopterPropulsion", "fmi3_fmu": "MulticopterPropulsion", "rotors_fmu": "MulticopterRotors",
        "rotors3_fmu": "MulticopterRotors"}


@pytest.fixture(scope="module", params=list(FMUS))
def shipped(request, tmp_path_factory):
    folder = tmp_path_factory.mktemp("shipped")
    fmu = folder / f"{FMUS[request.param]}.fmu"
    shutil.copy(request.getfixturevalue(request.param), fmu)
    delivery.write(fmu)
    return fmu


def test_the_files_beside_an_fmu_are_the_cross_checks(shipped):
    where, model = delivery.paths(shipped), shipped.stem
    assert {p.name for p in shipped.parent.iterdir()} == {shipped.name, f"{model}_README.md", f"{model}_in.csv",
                                                          f"{model}_ref.csv", f"{model}_ref.opt"}
    assert where["opt"].read_text().split() == ["StartTime,", "0.0", "StopTime,", "20.0", "StepSize,", "0.5",
                                                "RelTol,", "1e-06"]
    inputs, ref = read_csv(where["in"]), read_csv(where["ref"])
    outputs = [v.name for v in described(model).variables if v.causality == "output"]
    assert list(ref) == ["time", *outputs] and ref["time"] == inputs["time"] and len(inputs["time"]) == 41
    text = where["readme"].read_text()
    assert text.startswith(f"# {model}\n") and "## The reference run" in text and "## Outputs" in text
    at = inputs["time"].index(8.0)
    if model == "MulticopterPropulsion":
        assert list(inputs) == ["time", "weight", "pitch", "climb_rate", "head_wind"]
        # the inputs held over stretches: at 8 s the pitch of reference.toml; the forward speed follows one row
        # later, a row being recorded at the end of the step before it (the README)
        assert inputs["pitch"][at - 1:at + 1] == [0.0, 0.3]
        assert ref["forward_speed"][at] == 0.0 < ref["forward_speed"][at + 1]
        assert "| `weight` | N | 14.7 |" in text and '"esc.loaded_supply": false' in text
    else:
        assert list(inputs) == ["time", *(f"rotor[{k}].{n}" for k in range(1, 5)
                                          for n in ("throttle", "axial_speed", "edgewise_speed"))]
        # at 8 s rotors 1 and 3 get 0.6, 2 and 4 0.5: the yaw torque, exactly 0 while the four spin alike (equal
        # torques of alternating sign), follows (seen: -0.0434 N.m a row after the change, -0.0424 N.m the next)
        assert inputs["rotor[1].throttle"][at - 1:at + 1] == [0.65, 0.6]
        assert ref["yaw_torque"][at - 1] == 0.0 and ref["yaw_torque"][at + 2] < -0.01
        assert ref["rotor[5].speed"] == [0.0] * 41  # above vehicle.rotor_count: idle
        assert "| `rotor[1].throttle` | 1 | 0 | [0, 1] |" in text


def test_the_reference_run_is_the_fmus_own(shipped):
    where = delivery.paths(shipped)
    run = delivery.reference(shipped.stem)
    rows = delivery.input_rows(shipped.stem)
    again = simulate_fmu(str(shipped), stop_time=run["stop_time"], output_interval=run["step_size"],
                         input=rows, fmi_type="CoSimulation")
    ours = {n: [float(r[n]) for r in again] for n in again.dtype.names}
    assert max(d for _, d in compare(read_csv(where["ref"]), ours)) == 0.0  # the same machine: the same bits


def test_the_propulsion_readme_example_is_problem_1s_hover():
    """The example start-value set in fmu_src/MulticopterPropulsion/README.md is what Problem 1 flies."""
    text = (delivery.folder_of("MulticopterPropulsion") / "README.md").read_text()
    shown = json.loads(text.split("```json\n")[1].split("\n```")[0])
    settings, inputs = problems.flown("hover", interface.BY_NAME["weight"].start)
    assert shown == {**settings, **inputs}


def test_a_reference_run_naming_no_input_is_refused(monkeypatch, tmp_path):
    """A stretch of reference.toml naming what the FMU has no input for, or an input the first stretch leaves out,
    gets one line naming the file, the stretch and the name."""
    folder = tmp_path / "MulticopterPropulsion"
    folder.mkdir()
    monkeypatch.setattr(delivery, "folder_of", lambda model: folder)
    base = "start_time = 0.0\nstop_time = 1.0\nstep_size = 0.5\ntolerance = 1e-6\n[[stretch]]\nat = 0.0\nweight = 14.7\n"
    (folder / "reference.toml").write_text(base + "[[stretch]]\nat = 0.5\nwieght = 16.0\n")
    with pytest.raises(ValueError, match=r"reference.toml: stretch 2: 'wieght' is no input of MulticopterPropulsion "
                                         r"\(its inputs: throttle, pitch, weight,"):
        delivery.input_rows("MulticopterPropulsion")
    (folder / "reference.toml").write_text(base + "[[stretch]]\nat = 0.5\npitch = 0.1\n")
    with pytest.raises(ValueError, match="stretch 2: 'pitch' is not in the first stretch"):
        delivery.input_rows("MulticopterPropulsion")
    (folder / "reference.toml").write_text(base)
    assert delivery.input_rows("MulticopterPropulsion")["weight"].tolist() == [14.7] * 3
