"""What ships beside each FMU (validation/delivery.py): README.md, the reference run, its inputs and options."""
import shutil

import pytest
from fmpy import simulate_fmu

from multicopter import interface
from validation import delivery
from validation.dev.interop import compare, read_csv


@pytest.fixture(scope="module", params=["native_fmu", "fmi3_fmu"])
def shipped(request, tmp_path_factory):
    folder = tmp_path_factory.mktemp("shipped")
    fmu = folder / "MulticopterPropulsion.fmu"
    shutil.copy(request.getfixturevalue(request.param), fmu)
    delivery.write(fmu)
    return fmu


def test_the_files_beside_an_fmu_are_the_cross_checks(shipped):
    where = delivery.paths(shipped)
    assert {p.name for p in shipped.parent.iterdir()} == {shipped.name, "README.md", "MulticopterPropulsion_in.csv",
                                                          "MulticopterPropulsion_ref.csv", "MulticopterPropulsion_ref.opt"}
    assert where["opt"].read_text().split() == ["StartTime,", "0.0", "StopTime,", "20.0", "StepSize,", "0.5",
                                                "RelTol,", "1e-06"]
    inputs, ref = read_csv(where["in"]), read_csv(where["ref"])
    assert list(inputs) == ["time", "weight", "pitch", "climb_rate", "head_wind"] and len(inputs["time"]) == 41
    assert list(ref) == ["time", *(v.name for v in interface.OUTPUTS)] and ref["time"] == inputs["time"]
    # the inputs held over stretches: at 8 s the pitch of STRETCHES; the forward speed follows one row later, a row
    # being recorded at the end of the step before it (README.md)
    at = inputs["time"].index(8.0)
    assert inputs["pitch"][at - 1:at + 1] == [0.0, 0.3]
    assert ref["forward_speed"][at] == 0.0 < ref["forward_speed"][at + 1]
    text = where["readme"].read_text()
    assert text.startswith("# MulticopterPropulsion\n") and "| `weight` | N | 14.7 |" in text
    assert '"esc.loaded_supply": false' in text  # the example: Problem 1's settings


def test_the_reference_run_is_the_fmus_own(shipped):
    where = delivery.paths(shipped)
    rows = delivery.input_rows()
    again = simulate_fmu(str(shipped), stop_time=delivery.STOP, output_interval=delivery.STEP, input=rows,
                         fmi_type="CoSimulation")
    ours = {n: [float(r[n]) for r in again] for n in again.dtype.names}
    assert max(d for _, d in compare(read_csv(where["ref"]), ours)) == 0.0  # the same machine: the same bits
