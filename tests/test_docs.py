"""Documentation checks: every FMU variable documented with its unit; the README's examples run."""
import re
from pathlib import Path

import pytest
from fmpy import read_model_description

from validation.dev import docs, readme
from validation.dev import examples

from conftest import README


def test_every_fmu_variable_is_in_the_readme_with_its_unit(fmu):
    assert_documented(fmu)


def test_every_rotor_fmu_variable_is_documented_with_its_unit(rotors_fmu):
    assert_documented(rotors_fmu)


def assert_documented(fmu):
    rows = {m.group(1): m.group(2).strip() for m in re.finditer(r"^\| `([^`]+)` \|[^|]+\|[^|]+\| ([^|]+) \|",
                                                                  readme.where("variables").read_text(), re.M)}
    for v in read_model_description(str(fmu)).modelVariables:
        name = re.sub(r"\[\d+\]", "[k]", v.name)  # an indexed parameter has one row for every k
        assert name in rows, f"{v.name} is not documented in docs/variables.md"
        assert rows[name] == (v.unit or "-"), f"{v.name}: README says {rows[name]}, FMU says {v.unit}"


def test_readme_shows_the_two_commands():
    assert "make validate" in README and "make test" in README


def test_example_hover_endurance(fmu):
    assert examples.hover_endurance_with_fmpy(fmu) == pytest.approx(15.8, rel=0.02)  # Table II


def test_example_throttle_sweep(fmu):
    currents = examples.battery_current_over_a_throttle_sweep(fmu)
    assert all(b > a for a, b in zip(currents, currents[1:]))
    # Table III is at full throttle with I_control left out; here I_control = 1 A and the loaded supply.
    assert currents[-1] == pytest.approx(66.2 + 1.0, rel=0.02)


def test_example_units(fmu):
    units = examples.declared_units(fmu)
    assert units["motor.kv"] == "rpm/V" and units["battery.capacity"] == "mAh"
    assert units["remaining_endurance"] == "min" and units["motor_speed"] == "rpm"


def test_readme_variable_table_is_the_interface_table():
    from multicopter import interface

    stale = readme.stale({"variables": docs.variables_table(interface.VARIABLES),
                          "rotor-variables": docs.rotor_variables_table()})
    assert stale is None, stale


def test_docs_replaces_a_block_and_finds_a_stale_one(tmp_path):
    path = tmp_path / "README.md"
    path.write_text("intro\n" + readme.BEGIN.format("x") + "old\n" + readme.END.format("x") + "\nafter\n")
    assert readme.stale({"x": "new\n"}, path) == "README.md is stale (x): run `make docs`"
    path.write_text(readme.replaced(path.read_text(), {"x": "new\n"}))
    assert readme.blocks(path.read_text()) == {"x": "new\n"} and path.read_text().endswith("\nafter\n")
    assert readme.stale({"x": "new\n"}, path) is None
    with pytest.raises(KeyError, match="no block 'y'"):
        readme.replaced(path.read_text(), {"y": ""})


def test_readme_needs_nothing_outside_the_repository():
    for path in readme.DOCUMENTS:  # a fresh clone alone: links stay in the repository
        text = path.read_text()
        assert "shared/" not in text and "../../" not in text, path
        assert "../" not in text.replace("](../README.md)", ""), path


def test_a_block_rendered_elsewhere_is_held_to_its_last_printed_digit():
    shown = "hover 15.864 min, 4197.3 rpm, 17 A, 1.5e-05\n"
    assert readme.same_block(shown, "hover 15.865 min, 4197.2 rpm, 18 A, 1.6e-05\n")  # one unit each
    assert not readme.same_block(shown, "hover 15.866 min, 4197.3 rpm, 17 A, 1.5e-05\n")  # two units
    assert not readme.same_block(shown, "hover 15.864 min, 4197.3 rpm, 17 A, 1.5e-04\n")
    assert not readme.same_block(shown, "hover 15.864 s, 4197.3 rpm, 17 A, 1.5e-05\n")  # other words
    assert not readme.same_block(None, shown)


def test_the_rotor_example_drives_four_rotors_and_is_the_one_in_hosts_md(rotors_fmu):
    import inspect

    result = examples.four_throttles_with_fmpy(rotors_fmu)
    slow, fast = result["speed"][0], result["speed"][1]
    # the speed follows the duty cycle nearly in proportion ([1] eq. (30)): 0.6 / 0.55 is 9 % more; seen 8.3 %
    assert result["speed"][2] == slow and result["speed"][3] == fast and fast > slow * 1.05
    assert result["battery_current"] > 1.0  # the ESCs' currents and I_control
    hosts = (Path(__file__).resolve().parent.parent / "docs" / "hosts.md").read_text()
    assert inspect.getsource(examples.four_throttles_with_fmpy) in hosts
