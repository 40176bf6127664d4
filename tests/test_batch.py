"""The native batch back end (validation.batch): the native FMU's chain on whole arrays gives the FMU's numbers, and
the vectorised Python model's, over the paper's vehicles and random designs."""
import math

import numpy as np
import pytest

from fmu_build import batch as batch_build
from multicopter import interface, problems
from test_native import NATIVE_TOLERANCE
from validation.backend import FmuBackend
from validation.batch import NativeModel, backend, faster_backend
from validation.readers.vehicles import Vehicle, shipped_vehicles

# make kernels runs these as other CPUs compute: the Python model's side is numpy's, whose sin, cos and exp follow the
# CPU's vector units (an AVX-512 machine's results made the Problem 4 pitch bound below necessary)
pytestmark = pytest.mark.kernels
SEED = 34  # the random designs: the same every run
DESIGNS = 12
SPREAD = 0.3  # each random design's specifications: up to 30 % either side of the Table II vehicle's
# The pitch of the largest distance between two back ends that do not share their arithmetic (the C and numpy, whose
# sin and cos differ in the last bits, and differ by CPU: numpy's AVX-512 kernels against libm): Z is flat at its
# maximum, Z* - k (theta - theta*)^2 / 2, so distances that agree to NATIVE_TOLERANCE relative place the maximum only to
# about its square root, relative. (Seen on an AVX-512 machine: 1.35e-8.)
PITCH_AT_MAXIMUM = math.sqrt(NATIVE_TOLERANCE)


def assert_same(ours, theirs, where, alone=False):
    """Every quantity of two ``all_problems`` answers equal to NATIVE_TOLERANCE relative (flags, None, nan, inf and
    zeros exactly); Problem 4's, which one vehicle that cannot fly leaves out, nan or False in a batch.

    ``alone``: ``theirs`` is one vehicle asked alone, ``ours`` the same in a batch, on the same arithmetic. Problem 4's
    golden-section search refines the batch until its slowest vehicle's bracket is below PITCH_TOLERANCE, so the pitch
    of the largest distance is held to that (the distance, at its maximum, is flat there). Otherwise (the other back
    end's arithmetic) that pitch is held to PITCH_AT_MAXIMUM relative."""
    for name in ours.keys() - theirs.keys():
        assert name in problems.UNITS or name == "max_distance_no_headway", f"{where}: {name}"
        assert np.isnan(ours[name]) if name in problems.UNITS else not ours[name], f"{where}: {name}"
    ours = {name: ours[name] for name in theirs}
    for name, x in theirs.items():
        y = ours[name]
        if x is None or isinstance(x, (bool, np.bool_)):
            assert y == x, f"{where}: {name} {y!r} != {x!r}"
            continue
        x, y = float(x), float(y)
        if x == y or (math.isnan(x) and math.isnan(y)):
            continue
        if name == "max_distance_pitch":
            bound = math.degrees(problems.PITCH_TOLERANCE) if alone else PITCH_AT_MAXIMUM * max(abs(x), abs(y))
            assert abs(x - y) <= bound, f"{where}: {name} {y!r} vs {x!r}"
            continue
        assert abs(x - y) <= NATIVE_TOLERANCE * max(abs(x), abs(y)), f"{where}: {name} {y!r} vs {x!r}"


def per_design(values, k):
    """Design k's parameter values, each in its FMU type."""
    kinds = {"Boolean": bool, "Integer": int, "Real": float}
    return {n: kinds[interface.BY_NAME[n].type](np.asarray(v).ravel()[k] if np.ndim(v) else v)
            for n, v in values.items()}


PAPER = ("table2", "vehicle1", "vehicle2", "vehicle3", "test1", "test2", "inspire1", "matrice100")


@pytest.mark.parametrize("name", PAPER)
def test_the_native_batch_gives_the_fmus_numbers_for_the_papers_vehicles(native_fmu, name):
    v = shipped_vehicles()[name]
    problem4 = "vehicle.frontal_area" in v.parameters
    ours = problems.all_problems(NativeModel(v.all_parameters()), v.weight, problem4)
    with FmuBackend(v, native_fmu) as fmu:
        assert_same(ours, problems.all_problems(fmu, v.weight, problem4), f"{name} against the FMU")
    assert_same(ours, problems.all_problems(problems.Model(v.all_parameters()), v.weight, problem4),
                f"{name} against the Python model")


def random_designs():
    """DESIGNS designs around the Table II vehicle, every specification drawn at once; one in three flies its
    battery's discharge curve from a state of charge below full."""
    rng = np.random.default_rng(SEED)
    base = shipped_vehicles()["table2"]
    values = base.all_parameters()
    for name in ("propeller.diameter", "propeller.pitch", "motor.kv", "motor.no_load_current", "motor.resistance",
                 "esc.resistance", "battery.capacity", "battery.resistance", "vehicle.frontal_area"):
        values[name] = values[name] * rng.uniform(1 - SPREAD, 1 + SPREAD, DESIGNS)
    curve = np.arange(DESIGNS) % 3 == 0
    values["battery.discharge_curve"] = curve
    values["battery.initial_state_of_charge"] = np.where(curve, rng.uniform(0.6, 1.0, DESIGNS), 1.0)
    values["battery.voltage"] = np.where(curve, 3.9 * values["battery.cell_count"], values["battery.voltage"])
    return values, base.weight * rng.uniform(0.8, 1.3, DESIGNS)


def test_the_native_batch_gives_the_fmus_numbers_for_random_designs(native_fmu):
    values, weight = random_designs()
    ours = problems.all_problems(NativeModel(values), weight, problem4=True)
    python = problems.all_problems(problems.Model(values), weight, problem4=True)
    for k in range(DESIGNS):
        mine = {name: (x[k] if np.ndim(x) else x) for name, x in ours.items()}
        vehicle = Vehicle(f"design {k}", float(weight[k]), per_design(values, k))
        with FmuBackend(vehicle, native_fmu) as fmu:
            assert_same(mine, problems.all_problems(fmu, vehicle.weight, True), f"design {k} against the FMU",
                        alone=True)
        assert_same(mine, {name: (x[k] if np.ndim(x) else x) for name, x in python.items()},
                    f"design {k} against the Python model")
    assert np.isfinite(ours["max_distance"]).sum() >= DESIGNS // 2  # most fly Problem 4: its comparison is not empty


def test_a_grid_of_inputs_over_many_vehicles_is_each_element_alone():
    """The layout (groups of one vehicle, elements of a group) is only an order: a (pitches, vehicles) grid gives
    each element's own start."""
    values, weight = random_designs()
    pitches = np.linspace(0.0, 0.4, 5)[:, None]
    settings, inputs = problems.flown("max_speed", weight, pitches)
    grid = NativeModel(values).start(settings, inputs)
    assert grid["forward_speed"].shape == (5, DESIGNS)
    for k in (0, 4, DESIGNS - 1):
        alone = NativeModel(per_design(values, k)).start(settings, problems.inputs(float(weight[k]), True,
                                                                                   pitch=float(pitches[2, 0])))
        for name, x in alone.items():
            assert grid[name][2, k] == x or (math.isnan(x) and math.isnan(grid[name][2, k])), name
    assert grid["battery_current"].dtype == float and grid["motor_overcurrent"].dtype == bool


def test_a_hover_flown_to_the_reserve_is_the_python_models():
    values, weight = random_designs()
    settings, inputs = problems.flown("hover", weight)
    native = NativeModel(values).hover_to_reserve(settings, inputs, problems.HOVER_STEP)
    python = problems.Model(values).hover_to_reserve(settings, inputs, problems.HOVER_STEP)
    assert native.shape == (DESIGNS,)
    assert native == pytest.approx(python, rel=NATIVE_TOLERANCE, abs=0)
    # minutes: Problem 1 gives the Table II vehicle 15.7; the designs' capacity, weight and charge spread it (8 to 24)
    assert np.all((native > 5) & (native < 40))


def test_the_back_ends_are_named_and_an_unknown_one_is_refused():
    assert faster_backend(shipped_vehicles()["table2"].all_parameters()) == "python"
    assert faster_backend({"battery.discharge_curve": np.array([False, True])}) == "native"
    assert isinstance(backend("native", {}), NativeModel)
    assert isinstance(backend("python", {}), problems.Model)
    with pytest.raises(ValueError, match="backend 'numba': allowed python, native"):
        backend("numba", {})


def test_no_compiler_is_said_with_what_to_do(tmp_path):
    with pytest.raises(batch_build.BuildError, match="needs a C compiler: '/nonexistent/cc'.*--backend python"):
        batch_build.build(tmp_path, cc="/nonexistent/cc")
    assert not list(tmp_path.iterdir())


def test_the_library_is_named_by_its_sources(tmp_path):
    first = batch_build.build(tmp_path)
    assert batch_build.build(tmp_path) == first  # built once
    assert first.name.startswith("libmulticopter_batch-") and len(list(tmp_path.iterdir())) == 1
