"""An FMU any host can trust: saved state, many instances and FMUs in one process."""
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description

from validation.fmu import FmuError, PropulsionFmu

ROOT = Path(__file__).resolve().parent.parent
HOVER = {"esc.loaded_supply": False, "weight": 14.7, "trim": True}


def _run(p, steps, h=0.5, pitch=None):
    rows = []
    for k in range(steps):
        if pitch is not None:
            p.set(pitch=pitch(k))
        p.step(h)
        rows.append((p.time, tuple(p.get().values())))
    return rows


def test_fmu_declares_saved_state(fmu):
    cs = read_model_description(str(fmu)).coSimulation
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate


def test_restored_state_continues_bit_for_bit(instance):
    p = instance(**HOVER, **{"battery.capacity": 60.0})  # reserve after ~11 s: flags change on the way
    _run(p, 6, pitch=lambda k: 0.05 * k)
    saved = p.save_state()
    first = _run(p, 20, pitch=lambda k: 0.02 * k)
    p.restore_state(saved)
    again = _run(p, 20, pitch=lambda k: 0.02 * k)
    p.free_state(saved)
    assert first == again
    assert first[0][1] != first[-1][1]  # the run did evolve: charge, distance, reserve flag
    assert p.get(["reserve_reached"])["reserve_reached"]


def test_serialized_state_moves_to_another_instance(instance):
    a = instance(**HOVER)
    _run(a, 10, pitch=lambda k: 0.3)
    data = a.serialize_state(a.save_state())
    assert isinstance(data[0], bytes) and data[1] == pytest.approx(5.0)
    expected = _run(a, 10)
    b = instance(**HOVER)
    b.restore_state(b.deserialize_state(data))
    assert _run(b, 10) == expected


def test_rollback_of_an_empty_battery(instance):
    p = instance(**HOVER, **{"battery.capacity": 10.0})
    saved = p.save_state()
    with pytest.raises(Exception, match="battery empty"):
        _run(p, 5, h=1.0)
    p.restore_state(saved)
    out = p.get(["remaining_capacity", "reserve_reached", "distance"])
    assert out == {"remaining_capacity": 10.0, "reserve_reached": False, "distance": 0.0}
    p.step(1.0)  # stepping works again


def test_two_instances_of_one_fmu_keep_their_own_state(instance):
    small, large = instance(**HOVER, **{"battery.capacity": 3000.0}), instance(**HOVER)
    for _ in range(10):
        small.step(1.0)
        large.step(1.0)
        large.step(1.0)
    current = small.get(["battery_current"])["battery_current"]
    assert small.get(["remaining_capacity"])["remaining_capacity"] == pytest.approx(3000 - current * 10 / 3.6)
    assert large.get(["remaining_capacity"])["remaining_capacity"] == pytest.approx(5000 - current * 20 / 3.6)


def _variant_fmu(tmp_path, density):
    """An FMU built from a copy of the sources whose standard air density is changed."""
    src = tmp_path / "src"
    shutil.copytree(ROOT / "fmu_src", src / "fmu_src", ignore=shutil.ignore_patterns("__pycache__"))
    atmosphere = src / "fmu_src" / "multicopter" / "atmosphere.py"
    text = atmosphere.read_text()
    assert "STANDARD_DENSITY = 1.293" in text
    atmosphere.write_text(text.replace("STANDARD_DENSITY = 1.293", f"STANDARD_DENSITY = {density!r}"))
    dest = tmp_path / "variant.fmu"
    subprocess.run([sys.executable, "-m", "fmu_build.slave", str(dest)], check=True, capture_output=True,
                   cwd=src / "fmu_src")  # the copy's builder and model, first on the path
    return dest


def test_two_different_fmus_in_one_process_run_their_own_code(fmu, tmp_path):
    variant = _variant_fmu(tmp_path, 1.0)  # same module names but for the version tag
    names = [set(zipfile.ZipFile(f).namelist()) for f in (fmu, variant)]
    assert names[0] != names[1]  # different tags: the bundled modules cannot collide
    settings = {"weight": 14.7, "trim": False, "throttle": 1.0}
    with PropulsionFmu(settings, fmu) as a, PropulsionFmu(settings, variant) as b, \
            PropulsionFmu(settings, fmu) as a2:
        thrust = [p.get(["total_thrust"])["total_thrust"] for p in (a, b, a2)]
    # at full throttle the thinner air of the variant gives less thrust; the first FMU is unchanged
    assert thrust[0] == thrust[2]
    assert thrust[1] < thrust[0] * 0.9


def test_each_instance_gets_its_own_messages_after_fmpy_gave_the_proxy_a_logger(native_fmu):
    # fmpy's logger proxy keeps one logger per process; simulate_fmu leaves it pointing at its own, freed on return
    from fmpy import simulate_fmu

    simulate_fmu(str(native_fmu), stop_time=1.0, logger=lambda *args: None, debug_logging=True)
    with PropulsionFmu({"trim": False}, native_fmu, instance_name="a") as a:
        with pytest.raises(FmuError) as refused:
            PropulsionFmu({"propeller.diameter": -1.0}, native_fmu, instance_name="b")
        a.set(throttle=1.5)
        a.step(1.0)
    assert refused.value.messages == ["[ERROR] propeller.diameter = -1.0 m is out of range: allowed [0.01, 10] m"]
    assert a.messages and all("throttle" in m for m in a.messages), a.messages
