"""Long runs of today's FMU against the runs recorded before the flight model moved out of the slave."""
import json

import pytest

import golden
from test_native import NATIVE_TOLERANCE


@pytest.fixture(scope="module")
def recorded():
    return json.loads(golden.GOLDEN.read_text())


@pytest.mark.parametrize("run", ["hover_to_reserve", "changing_inputs", "survey_mission"])
def test_run_is_the_recorded_one_to_the_last_bit(fmu, kind, recorded, run):
    rows, messages = {"hover_to_reserve": golden.hover_to_reserve, "changing_inputs": golden.changing_inputs,
                      "survey_mission": golden.survey_mission}[run](fmu)
    expected_rows, expected_messages = recorded[run]["rows"], recorded[run]["messages"]
    assert len(rows) == len(expected_rows)
    # the pythonfmu FMU runs the same Python code: the same bits; the native one is held to 1e-12
    tolerance = 0.0 if kind == "pythonfmu" else NATIVE_TOLERANCE
    for i, (row, expected) in enumerate(zip(rows, expected_rows)):
        names = list(expected)
        assert [float(row[n]) for n in names] == pytest.approx([float(expected[n]) for n in names], rel=tolerance,
                                                              abs=0), f"{run}: record {i}"
    assert messages == expected_messages
