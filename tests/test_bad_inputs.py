"""Every bad parameter and input case of validation/bad_inputs.py, as README.md's table documents it."""
import re

import pytest
from fmpy import extract

from validation import docs
from validation.bad_inputs import CASES, render_table, run_case

from conftest import README


def _documented():
    """{row number: (answer, message)} from README.md's bad-input table."""
    rows = {}
    for line in README.splitlines():
        m = re.match(r"^\| (\d+) \| `[^`]+` \| [^|]+ \| [^|]+ \| ([^|]+) \| (.*) \|$", line)
        if m:
            rows[int(m.group(1))] = (m.group(2).strip(), m.group(3).strip())
    return rows


@pytest.fixture(scope="module")
def unzipped(fmu):
    return extract(str(fmu))


def test_there_are_at_least_30_cases():
    assert len(CASES) >= 30 and len(_documented()) == len(CASES)


@pytest.mark.parametrize("number", range(1, len(CASES) + 1), ids=[f"{i}-{c[0]}={c[1]}-{c[2]}"
                                                                   for i, c in enumerate(CASES, 1)])
def test_case_answers_as_documented(fmu, unzipped, number):
    name, value, when = CASES[number - 1]
    answer, message = run_case(fmu, unzipped, name, value, when)
    assert (answer, message.replace("|", "/")) == _documented()[number]
    assert "Fatal" not in answer
    if "Discard" in answer or message.startswith("[Error]"):
        assert name in message or "battery empty" in message  # the message names the variable


def test_readme_table_is_the_rendered_one(fmu, unzipped):
    rows = [run_case(fmu, unzipped, *case) for case in CASES]
    stale = docs.stale({"bad-inputs": render_table(rows)})
    assert stale is None, stale
