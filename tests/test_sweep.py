"""Design sweeps and uncertainty bands: the vectorised model against the FMU, files, Dask, CLI."""
import json
import math
import re

import numpy as np
import pyarrow.parquet as pq
import pytest

from multicopter import problems
from validation.paper import fmu_problems
from validation.design import sweep as sweeps
from validation.design import uncertainty
from validation.__main__ import main
from validation.commands import VERIFY_TOLERANCE
from validation.readers import catalogues
from validation.readers.vehicles import VEHICLES, load_vehicle, vehicle_from_dict

EXAMPLE = VEHICLES.parent / "sweeps" / "quad_candidates.toml"


@pytest.fixture(scope="module")
def example():
    return catalogues.load_sweep(EXAMPLE)


def test_the_example_is_the_product_of_its_catalogues(example):
    assert example.shape == (4, 4, 3, 4, 2, 2) and example.size == 768
    values, weight, idx = catalogues.design_values(example, np.array([0, 767]))
    # design 0: APC 10x4.5 MR, the 890 KV motor, 30 A ESC, ACE 4000 mAh on 4 rotors, no payload:
    # G = 9.8 (0.45 + 4 (0.020 + 0.060 + 0.025) + 0.320) N
    assert weight[0] == pytest.approx(9.8 * (0.45 + 4 * (0.020 + 0.060 + 0.025) + 0.320), rel=1e-12)
    # design 767: DJI 1345, DJI 3510, the DJI ESC, the 6S 5000 mAh pack on 6 rotors with 0.5 kg
    assert weight[1] == pytest.approx(9.8 * (0.70 + 6 * (0.013 + 0.106 + 0.020) + 0.750 + 0.5), rel=1e-12)
    assert values["motor.kv"][1] == 350 and values["vehicle.rotor_count"][1] == 6


@pytest.mark.parametrize("problem4", [False, True])
def test_the_sweeps_numbers_are_the_fmus(example, fmu, problem4):
    worst, quantity, design, flags = sweeps.verify(example, 8 if problem4 else 30, fmu, problem4, seed=3)
    assert worst <= VERIFY_TOLERANCE, (quantity, design)
    assert flags == 0


MEASURED = VEHICLES / "measured" / "table2_mas10x5.toml"


@pytest.mark.parametrize("vehicle", ["table2", str(MEASURED)])
@pytest.mark.parametrize("state_of_charge", [None, 0.5])
def test_the_vectorised_problems_are_the_fmus(fmu, vehicle, state_of_charge):
    """One problem layer: its vectorised back end and the FMU give the same numbers, measured propeller and
    discharge curve included."""
    v = load_vehicle(vehicle)
    if state_of_charge:
        v = v.with_parameters(**{"battery.discharge_curve": True, "battery.initial_state_of_charge": state_of_charge})
    ours = problems.all_problems(problems.Model(v.all_parameters()), v.weight, problem4=True)
    theirs = fmu_problems.all_problems(v, fmu)
    assert ours.keys() == theirs.keys()
    for name, x in theirs.items():
        if isinstance(x, bool) or x is None:
            assert ours[name] == x, name
        else:
            assert ours[name] == pytest.approx(x, rel=1e-9), name
    if vehicle != "table2" and not state_of_charge:
        assert theirs["hover_endurance"] == pytest.approx(13.78, abs=5e-3)  # issue 14: `problems` gives 13.78 min


def test_a_sweep_on_a_measured_propeller_is_the_fmus(fmu, tmp_path):
    (tmp_path / "s.toml").write_text(f'name = "measured"\nbase = "{MEASURED}"\nframe_mass = 1.5\npayload = [0.0, 0.3]\n')
    sweep = catalogues.load_sweep(tmp_path / "s.toml")
    columns = sweeps.evaluate(sweep, 0, sweep.size)
    assert columns["weight"][0] == pytest.approx(14.7, rel=1e-15)  # frame_mass 1.5 kg, the base's parts weigh 0
    assert columns["hover_endurance"][0] == pytest.approx(fmu_problems.hover(load_vehicle(MEASURED), fmu)
                                                          ["hover_endurance"], rel=1e-12)
    worst, quantity, design, flags = sweeps.verify(sweep, 2, fmu, problem4=True)
    assert worst <= VERIFY_TOLERANCE and flags == 0, (quantity, design)


def test_one_design_at_a_time_gives_the_rows_of_a_chunk(example):
    chunk = sweeps.evaluate(example, 0, example.size)
    for design in (0, 100, 767):
        one = sweeps.evaluate_designs(example, np.array([design]))
        for name, column in chunk.items():
            assert np.array_equal(one[name], column[design:design + 1], equal_nan=True), name


def test_run_writes_parquet_and_csv_and_summarises(example, tmp_path):
    summary = sweeps.run(example, tmp_path / "r.parquet", chunk=100)  # eight chunks
    table = pq.read_table(tmp_path / "r.parquet")
    assert table.num_rows == 768 and list(table.column("design").to_numpy()) == list(range(768))
    assert table.schema.field("hover_endurance").metadata == {b"unit": b"min"}
    assert table.column("propeller").to_pylist()[0] == "APC 10x4.5 MR"
    feasible = table.column("feasible").to_numpy()
    assert summary.evaluated == 768 and summary.feasible == feasible.sum() > 0
    endurance = table.column("hover_endurance").to_numpy()
    assert np.allclose(summary.best["hover_endurance"], np.sort(endurance[feasible])[::-1][:10], rtol=0)
    saturated = table.column("hover_throttle_saturated").to_numpy()
    assert saturated.any() and np.isnan(endurance[saturated]).all()  # infeasible rows stay, flagged, nan
    sweeps.run(example, tmp_path / "r.csv")
    lines = (tmp_path / "r.csv").read_text().splitlines()
    assert len(lines) == 769 and lines[0].startswith('"design","propeller","motor"')


def assert_same_rows(a, b, where):
    assert a.schema == b.schema, where
    for name in a.column_names:
        x, y = a.column(name), b.column(name)
        if name in catalogues.GROUPS:
            assert x.to_pylist() == y.to_pylist(), (where, name)
        else:
            assert np.array_equal(x.to_numpy(), y.to_numpy(), equal_nan=x.type == "double"), (where, name)


def assert_same_summary(a, b, where):
    assert (a.evaluated, a.feasible) == (b.evaluated, b.feasible), where
    for k in ("best", "front"):
        x, y = getattr(a, k), getattr(b, k)
        assert x.keys() == y.keys() and all(np.array_equal(x[n], y[n]) for n in x), (where, k)


def test_dask_workers_and_an_existing_cluster_give_identical_rows(example, tmp_path):
    """One file written by the client, or a dataset (a directory) whose files the workers write: the in-process
    run's rows and summary either way."""
    from dask.distributed import LocalCluster

    local = sweeps.run(example, tmp_path / "local.parquet", chunk=200)
    runs = {out: sweeps.run(example, tmp_path / out, chunk=200, workers=2) for out in ("workers.parquet", "workers")}
    with LocalCluster(n_workers=1, threads_per_worker=1, dashboard_address=None) as cluster:
        runs.update({out: sweeps.run(example, tmp_path / out, chunk=200, scheduler=cluster.scheduler_address)
                     for out in ("cluster.parquet", "cluster")})
    a = pq.read_table(tmp_path / "local.parquet")
    for out, summary in runs.items():
        assert_same_rows(a, pq.read_table(tmp_path / out), out)
        assert_same_summary(local, summary, out)
    # 768 designs in chunks of 200: four chunks, four files
    assert sorted(p.name for p in (tmp_path / "workers").iterdir()) == [f"part-0000{k}.parquet" for k in range(4)]


def test_a_dataset_is_the_files_rows_and_replaces_an_earlier_sweeps_parts(example, tmp_path):
    one = sweeps.run(example, tmp_path / "r.parquet", chunk=100)
    (tmp_path / "r").mkdir()
    for name in ("part-00099.parquet", "notes.txt"):  # a longer sweep's last part; a file of the user's own
        (tmp_path / "r" / name).write_text("x")
    parts = sweeps.run(example, tmp_path / "r", chunk=100)  # eight chunks, eight files
    assert sorted(p.name for p in (tmp_path / "r").iterdir()) == ["notes.txt"] + [f"part-0000{k}.parquet"
                                                                                  for k in range(8)]
    assert_same_rows(pq.read_table(tmp_path / "r.parquet"), pq.read_table(tmp_path / "r", ignore_prefixes=["notes"]),
                     "dataset")
    assert_same_summary(one, parts, "dataset")
    (tmp_path / "plain").write_text("x")
    with pytest.raises(catalogues.SweepFileError, match="--out .*plain: a file; a path without a suffix is a dataset"):
        sweeps.run(example, tmp_path / "plain")


def test_an_error_writing_on_the_writers_thread_reaches_the_caller(example, tmp_path, monkeypatch):
    from validation.design import results

    def full(self, table):
        raise OSError("No space left on device")

    monkeypatch.setattr(results.Writer, "write", full)
    with pytest.raises(OSError, match="No space left on device"):
        sweeps.run(example, tmp_path / "r.parquet", chunk=100)


def test_the_summary_does_not_depend_on_the_chunks(example):
    """The best designs and the front, merged chunk by chunk, are those of every row at once, ties in order."""
    whole = sweeps.run(example, chunk=example.size)
    for chunk in (1, 7, 100):
        assert_same_summary(whole, sweeps.run(example, chunk=chunk), chunk)
    rows = sweeps.evaluate(example, 0, example.size)
    ok = rows["feasible"]
    assert list(whole.best["design"]) == list(rows["design"][ok][np.argsort(-rows["hover_endurance"][ok],
                                                                            kind="stable")[:sweeps.BEST]])


def test_the_pivots_drop_only_designs_off_the_front():
    """The front with its pivots' shortcut is the plain one (sort by endurance then load, keep each load above all
    before it), on ties, repeats and nans."""
    rng = np.random.default_rng(5)
    for trial in range(200):
        n = int(rng.integers(1, 2000))
        e = rng.integers(0, 15, n).astype(float) if trial % 2 else rng.uniform(0, 1, n)
        m = rng.integers(0, 15, n).astype(float) if trial % 3 else rng.uniform(0, 1, n)
        if trial % 5 == 0:
            m[rng.integers(0, n, 3)] = np.nan
        if trial % 7 == 0:
            e[rng.integers(0, n, 3)] = np.nan
        order = np.lexsort((-m, -e))
        running = np.maximum.accumulate(np.concatenate([[-np.inf], m[order][:-1]]))
        plain = order[m[order] > running]
        e_front, m_front, d_front = sweeps.pareto_front(e, m, np.arange(n))
        assert list(d_front) == list(plain), trial


def test_pareto_front():
    e, m, d = sweeps.pareto_front(np.array([10.0, 12.0, 11.0, 9.0, 12.0]), np.array([1.0, 0.5, 0.8, 2.0, 0.4]),
                                  np.arange(5))
    assert list(d) == [1, 2, 0, 3]  # design 4 is beaten by design 1 on both; the rest trade off


@pytest.mark.parametrize("row, message", [
    ("name,mass,diameter,pitch,blade_count,colour\nx,0.02,0.25,0.11,2,red\n", "unknown column.s. colour"),
    ("name,mass,diameter,blade_count\nx,0.02,0.25,2\n", r"missing column\(s\) pitch"),
    ("name,mass,diameter,pitch,blade_count\nx,0.02,25,0.11,2\n",
     r"row 2 \(x\): propeller.diameter = 25.0 m is out of range: allowed \[0.01, 10\] m"),
    ("name,mass,diameter,pitch,blade_count\nx,heavy,0.25,0.11,2\n", r"row 2 \(x\): mass = 'heavy': a number and a unit"),
    ("name,mass,diameter,pitch,blade_count\nx,20 g,10 in,4.5 in,2.5\n", r"row 2 \(x\): \[propeller\] blade_count = 2.5: a whole"),
])
def test_bad_catalogues_are_named_by_file_row_and_column(tmp_path, row, message):
    (tmp_path / "props.csv").write_text(row)
    (tmp_path / "s.toml").write_text('base = "table2"\n[catalogues]\npropeller = "props.csv"\n')
    with pytest.raises(catalogues.SweepFileError, match=message):
        catalogues.load_sweep(tmp_path / "s.toml")


def test_bad_sweep_file_lists_every_problem(tmp_path):
    (tmp_path / "s.toml").write_text('base = "table2"\nrotor_count = [4, 4.5]\nframe_mass = { 4 = 0.4 }\n'
                                     'payloads = [1]\n[catalogues]\nmotr = "m.csv"\n')
    with pytest.raises(catalogues.SweepFileError) as err:
        catalogues.load_sweep(tmp_path / "s.toml")
    text = str(err.value)
    assert "unknown key(s) payloads" in text and "rotor_count = [4, 4.5]" in text and "[catalogues] motr" in text


def test_cli_sweep(fmu, tmp_path, capsys):
    out = tmp_path / "result.parquet"
    assert main(["sweep", str(EXAMPLE), "--out", str(out), "--plot", "--plot-dir", str(tmp_path), "--verify", "5",
                 "--fmu", str(fmu)]) == 0
    text = capsys.readouterr().out
    assert "evaluated 768 designs" in text and "the ten longest hovers among them" in text
    deviation = float(re.search(r"largest relative deviation (\S+?)[;( ]", text).group(1))
    assert deviation <= VERIFY_TOLERANCE
    assert (tmp_path / "sweep_quad_candidates.png").read_bytes()[:4] == b"\x89PNG"
    assert pq.read_table(out).num_rows == 768
    assert main(["sweep", str(EXAMPLE), "--out", str(tmp_path / "x.txt"), "--fmu", str(tmp_path / "none.fmu")]) == 2


def test_uncertainty_band_brackets_the_nominal(fmu):
    v = load_vehicle("table2")
    summary, draws, drawn, spread = uncertainty.band(v, 4000, seed=1)
    assert drawn == uncertainty.PAPER_RANGES and spread is None
    hover = summary["hover_endurance"]
    assert hover["nominal"] == pytest.approx(fmu_problems.hover(v, fmu)["hover_endurance"], rel=1e-9)  # the FMU's
    assert hover["p5"] < hover["nominal"] < hover["p95"] and hover["p5"] < hover["p50"] < hover["p95"]
    assert summary == uncertainty.band(v, 4000, seed=1)[0]  # reproducible by seed
    narrow = vehicle_from_dict({"weight": 14.7, **{s: dict(t) for s, t in _sections(v).items()},
                                "uncertainty": {"propeller.position_coefficient": [0.49, 0.51]}})
    tight = uncertainty.band(narrow, 4000, seed=1)[0]["hover_endurance"]
    assert tight["p95"] - tight["p5"] < (hover["p95"] - hover["p5"]) / 5


def _sections(vehicle):
    sections = {}
    for name, value in vehicle.parameters.items():
        group, key = name.split(".", 1)
        sections.setdefault(group, {})[key] = value
    return sections


@pytest.mark.parametrize("state_of_charge", [None, 0.5])
def test_the_uncertainty_nominal_is_the_problems_answer(fmu, state_of_charge):
    v = load_vehicle(MEASURED)
    args = ["uncertainty", str(MEASURED), "--samples", "200", "--json"]
    if state_of_charge:
        args += ["--state-of-charge", str(state_of_charge)]
        v = v.with_parameters(**{"battery.discharge_curve": True, "battery.initial_state_of_charge": state_of_charge})
    theirs = fmu_problems.all_problems(v, fmu, head_wind=2.0)
    summary = uncertainty.band(v, 200, head_wind=2.0)[0]
    for name, s in summary.items():
        assert s["nominal"] == pytest.approx(theirs[name], rel=1e-9), name
    assert "max_distance" in summary


def test_bad_uncertainty_table_is_refused():
    with pytest.raises(Exception, match=r"\[uncertainty\] propeller.position_coefficient = \[0.6, 0.5\]"):
        vehicle_from_dict({"weight": 14.7, "uncertainty": {"propeller.position_coefficient": [0.6, 0.5]}})
    with pytest.raises(Exception, match=r"\[uncertainty\] propeller.zeta: not a Real FMU parameter"):
        vehicle_from_dict({"weight": 14.7, "uncertainty": {"propeller.zeta": [0.4, 0.5]}})


def test_cli_uncertainty_json_and_problems_band(fmu, capsys):
    assert main(["uncertainty", "table2", "--samples", "2000", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(sweeps.QUANTITIES) <= set(out) and set(out["hover_endurance"]) == {"p5", "p50", "p95", "mean",
                                                                                     "nominal", "nominal_percentile"}
    assert 0 <= out["hover_endurance"]["nominal_percentile"] <= 100
    assert main(["problems", "table2", "--uncertainty", "2000", "--fmu", str(fmu)]) == 0
    text = capsys.readouterr().out
    assert "uncertainty band over the propeller constants" in text and "hover_endurance" in text.split("uncertainty band")[1]
    assert math.isfinite(out["max_load"]["p95"])


def test_the_band_of_a_calibrated_propeller_is_its_held_out_spread(capsys):
    """Issue 25, item 5: the database model's band draws C_T and C_P log-normal with its held-out errors' spread, so
    the nominal sits near the middle; the paper's model keeps eq. (8)'s ranges."""
    from validation.design import uncertainty
    from validation.readers.propeller_data import DATABASE, read_calibration

    vehicle = load_vehicle("matrice100")  # names no propeller model: the database model
    assert uncertainty.ranges(vehicle) == {} and uncertainty.ranges(load_vehicle("table2")) == uncertainty.PAPER_RANGES
    shipped = read_calibration()[DATABASE]
    summary, draws, _, spread = uncertainty.band(vehicle, 4000, seed=0)
    # inside the data (a 13 in propeller, hover and full throttle in its Reynolds numbers): the held-out spread as it
    # was, not widened
    assert (spread.thrust, spread.power) == spread.inside == pytest.approx(
        (shipped["held_out_thrust_error"] * math.sqrt(math.pi / 2), shipped["held_out_power_error"] * math.sqrt(math.pi / 2)))
    assert not spread.widened and spread.line() == ""
    # draws centred on the model and the current monotone in C_P: the nominal at p50, give or take the sampling of
    # 4000 draws (a percentile's standard error is 100 sqrt(0.25 / 4000) = 0.8 points; 10 allowed)
    assert 40 <= summary["hover_battery_current"]["nominal_percentile"] <= 60
    assert summary["hover_battery_current"]["p5"] < summary["hover_battery_current"]["nominal"] < \
        summary["hover_battery_current"]["p95"]
    # a family asked for on the command line is the model drawn around, with its own spread
    apcsf = load_vehicle("table2").with_propeller_family("apcsf")
    assert uncertainty.ranges(apcsf) == {} and uncertainty.propeller_spread(apcsf, [5000.0]).inside[0] == \
        pytest.approx(read_calibration()["apcsf"]["held_out_thrust_error"] * math.sqrt(math.pi / 2))
    assert main(["uncertainty", "matrice100", "--samples", "500", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["ranges"] == {} and out["log_sigma"]["propeller.power_coefficient"] == pytest.approx(spread.power)
    assert out["reach"] is None and out["outside_data"] == {"diameter": 0.0, "pitch_ratio": 0.0, "reynolds": 0.0}
