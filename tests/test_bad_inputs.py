"""Every bad parameter and input case of validation/bad_inputs.py, on both FMUs, as README.md's table says."""
import re

import pytest
from fmpy import extract

from validation.dev import readme
from validation.dev.bad_inputs import CASES, render_table, run_case



def _documented():
    """{row number: (pythonfmu answer, native answer, message)} from README.md's bad-input table."""
    rows = {}
    for line in readme.blocks(readme.where("bad-inputs").read_text())["bad-inputs"].splitlines():
        m = re.match(r"^\| (\d+) \| `[^`]+` \| [^|]+ \| [^|]+ \| ([^|]+) \| ([^|]+) \| (.*) \|$", line)
        if m:
            rows[int(m.group(1))] = tuple(g.strip() for g in m.groups()[1:])
    return rows


@pytest.fixture(scope="module")
def answers(python_fmu, native_fmu):
    """{kind: [run_case result per case]} for both FMUs."""
    result = {}
    for kind, fmu in (("pythonfmu", python_fmu), ("native", native_fmu)):
        unzipped = extract(str(fmu))
        result[kind] = [run_case(fmu, unzipped, *case) for case in CASES]
    return result


def test_there_are_at_least_30_cases():
    assert len(CASES) >= 30 and len(_documented()) == len(CASES)


@pytest.mark.parametrize("number", range(1, len(CASES) + 1), ids=[f"{i}-{c[0]}={c[1]}-{c[2]}"
                                                                   for i, c in enumerate(CASES, 1)])
def test_case_answers_as_documented(answers, number):
    name, value, when, *_ = CASES[number - 1]
    python, native = answers["pythonfmu"][number - 1], answers["native"][number - 1]
    assert python[2] == native[2]  # both FMUs log the same message
    documented = _documented()[number]
    assert documented[2] == python[2].replace("|", "/")
    for (answer, level, message), shown in ((python, documented[0]), (native, documented[1])):
        assert shown == (f"{answer}; logged at {level}" if level else answer)
        assert "Fatal" not in answer
        if "Discard" in answer or "Error" in answer or level == "Error":
            assert name in message or "battery empty" in message  # the message names the variable
    if when == "init" and python[1] == "Error":
        # the native FMU refuses bad parameters where FMI says: at fmi2ExitInitializationMode
        assert native[0] == "exitInitializationMode Error"


def test_readme_table_is_the_rendered_one(answers):
    stale = readme.stale({"bad-inputs": render_table(answers)})
    assert stale is None, stale
