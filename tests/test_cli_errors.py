"""No traceback anywhere: every subcommand, given what a user can type wrong, ends with one line naming the problem
and exit status 2."""
import os
import subprocess
import sys

import pytest

from validation.__main__ import main
from validation.readers.vehicles import VEHICLES

SURVEY = str(VEHICLES.parent / "missions" / "survey.toml")
SWEEP = str(VEHICLES.parent / "sweeps" / "quad_candidates.toml")
NOWHERE = "/proc/no/such/folder"  # not writable, even as root
# (arguments, what the error line must say)
CASES = [
    (["validate", "--fmu", "/nonexistent.fmu"], "no FMU at /nonexistent.fmu"),
    (["problems", "nosuch"], "nosuch: no such vehicle file"),
    (["problems", "/tmp"], "/tmp: a folder, not a vehicle file"),
    (["problems", "README.md"], "README.md: not a TOML file"),
    (["problems", "table2", "--csv", f"{NOWHERE}/x.csv"], f"{NOWHERE}/x.csv"),
    (["problems", "table2", "--plot", "--out", NOWHERE], "/proc/no"),
    (["problems", "table2", "--speed", "-1"], "--speed: -1: allowed >= 0 m/s"),
    (["problems", "table2", "--state-of-charge", "2"], "--state-of-charge: 2: allowed (0, 1]"),
    (["problems", "table2", "--uncertainty", "-1"], "--uncertainty: -1: allowed >= 0"),
    (["problems", "table2", "--head-wind", "abc"], "--head-wind"),
    (["problems", "table2", "--head-wind", "5 kg"], "'kg' is not a unit of m/s"),
    (["uncertainty", "table2", "--samples", "0"], "--samples: 0: allowed >= 1"),
    (["uncertainty", "table2", "--samples", "-5"], "--samples: -5: allowed >= 1"),
    (["uncertainty", "table2", "--samples", "10", "--plot", "--out", NOWHERE], "/proc/no"),
    (["mission", "nosuch.toml"], "nosuch.toml"),
    (["mission", SURVEY, "--step", "0"], "--step: 0: allowed > 0 s"),
    (["mission", SURVEY, "--step", "-1"], "--step: -1: allowed > 0 s"),
    (["mission", SURVEY, "--csv", f"{NOWHERE}/x.csv"], f"{NOWHERE}/x.csv"),
    (["sweep", "Makefile"], "Makefile"),
    (["sweep", SWEEP, "--out", "x.txt"], "--out x.txt: allowed a .parquet or a .csv file"),
    (["sweep", SWEEP, "--workers", "0"], "--workers: 0: allowed >= 1"),
    (["sweep", SWEEP, "--verify", "-1"], "--verify: -1: allowed >= 0"),
    (["sweep", SWEEP, "--out", f"{NOWHERE}/x.parquet"], "/proc/no"),
    (["calibrate", "--bogus"], "unrecognized arguments: --bogus"),
    (["propeller", "--family", "apcsf", "--diameter", "-3", "--pitch", "4", "--rpm", "3000"],
     "--diameter: -3: allowed > 0 in"),
    (["propeller", "--data", "nosuch.txt", "--rpm", "3000"], "nosuch.txt"),
    (["propeller", "--family", "apcsf", "--diameter", "10", "--pitch", "4.7", "--rpm", "0"], "--rpm: 0: allowed > 0"),
    (["propeller", "--rpm", "3000"], "--diameter and --pitch [in] are needed (or --data FILE)"),
    (["parameters", "nosuch"], "nosuch: no such vehicle file"),
    (["parameters", "table2", "--ssv", f"{NOWHERE}/v.ssv"], "/proc/no"),
    (["fit-area", "vehicle1", "-5"], "max_speed: -5: allowed > 0 m/s"),
    (["fit-area", "vehicle1", "fast"], "max_speed"),
]


@pytest.mark.parametrize("argv, says", CASES, ids=[" ".join(a)[:60] for a, _ in CASES])
def test_a_bad_argument_is_one_line_and_status_2(argv, says, fmu, capsys):
    if argv[0] not in ("validate", "calibrate", "propeller", "parameters", "uncertainty") and "--fmu" not in argv:
        argv = [*argv, "--fmu", str(fmu)]
    try:
        status = main(argv)
    except SystemExit as exc:  # argparse's usage error
        status = exc.code
    assert status == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err and "Traceback" not in "\n".join(err)
    assert "error: " in err[-1] and says in err[-1], err[-1]


def test_a_closed_pipe_is_one_line_and_status_2(fmu):
    """The reader has gone (`| head` that has read its line) before the command writes: one line, status 2."""
    read, write = os.pipe()
    os.close(read)  # closed before anything is written, so that the writing fails whatever the timing
    try:
        done = subprocess.run([sys.executable, "-m", "validation", "problems", "table2", "--fmu", str(fmu)],
                              stdout=write, stderr=subprocess.PIPE, text=True)
    finally:
        os.close(write)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == ["error: the output was closed before the command finished"]


def test_a_command_given_what_is_not_an_fmi2_fmu_says_so_in_one_line(fmi3_fmu, capsys):
    for fmu, says in ((fmi3_fmu, "an FMI 3.0 FMU: this command drives an FMI 2.0 Co-Simulation FMU"),
                      (VEHICLES / "table2.toml", "not an FMU (an FMU is a zip archive")):
        assert main(["problems", "table2", "--fmu", str(fmu)]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"error: --fmu {fmu}: {says}") and err.count("\n") == 1, err
    assert main(["system", str(VEHICLES / "table2.toml")]) == 2
    err = capsys.readouterr().err
    assert "table2.toml: not an SSP package (a zip archive holding SystemStructure.ssd" in err and err.count("\n") == 1


@pytest.mark.parametrize("builder", ["fmu_build.slave", "fmu_build.native", "fmu_build.rotors", "fmu_build.system", "validation.closed_loop"])
def test_the_builders_answer_help(builder, tmp_path):
    done = subprocess.run([sys.executable, "-m", builder, "--help"], capture_output=True, text=True, cwd=tmp_path,
                          timeout=60)
    assert done.returncode == 0 and done.stdout.startswith("usage: ") and not done.stderr, done.stderr
    assert list(tmp_path.iterdir()) == []  # nothing built, nothing named --help


def test_the_closed_loop_examples_have_one_command_line(tmp_path, capsys):
    """python -m validation.closed_loop writes either example's package, and names the make target of a missing FMU."""
    from validation.closed_loop.__main__ import main as closed_loop

    for example, target in (("altitude_hold", "make native"), ("quadrotor", "make rotors")):
        with pytest.raises(SystemExit) as exit_:
            closed_loop([example, str(tmp_path / "none.fmu"), str(tmp_path / "x.ssp")])
        assert exit_.value.code == 2
        err = capsys.readouterr().err
        assert f"fmu: no file {tmp_path / 'none.fmu'} ({target} builds" in err
    assert not (tmp_path / "x.ssp").exists()
