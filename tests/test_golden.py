"""Long runs of today's FMU against the runs recorded before the flight model moved out of the slave, on another
machine (golden.GOLDEN_TOLERANCE)."""
import json

import pytest

import golden

pytestmark = pytest.mark.kernels  # make kernels runs these as other CPUs compute


@pytest.fixture(scope="module")
def recorded():
    return json.loads(golden.GOLDEN.read_text())


@pytest.mark.parametrize("run", ["hover_to_reserve", "changing_inputs", "survey_mission"])
def test_run_is_the_recorded_one(fmu, recorded, run):
    rows, messages = {"hover_to_reserve": golden.hover_to_reserve, "changing_inputs": golden.changing_inputs,
                      "survey_mission": golden.survey_mission}[run](fmu)
    expected_rows, expected_messages = recorded[run]["rows"], recorded[run]["messages"]
    assert len(rows) == len(expected_rows)
    tolerance = golden.GOLDEN_TOLERANCE  # recorded on another machine: its reason beside it
    for i, (row, expected) in enumerate(zip(rows, expected_rows)):
        names = list(expected)
        assert [float(row[n]) for n in names] == pytest.approx([float(expected[n]) for n in names], rel=tolerance,
                                                              abs=0), f"{run}: record {i}"
    assert messages == expected_messages


def test_a_run_twice_on_one_machine_is_the_same_to_the_last_bit(fmu):
    assert golden.changing_inputs(fmu) == golden.changing_inputs(fmu)
