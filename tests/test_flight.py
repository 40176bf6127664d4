"""multicopter.flight on its own: one flight and many flights at once step alike."""
import math

import numpy as np
import pytest

from multicopter import flight, interface, powertrain

SPEC = flight.propulsion({v.name: v.start for v in interface.PARAMETERS})  # Tables II-V
CAPACITY = SPEC.capacity  # [C]


def _point(current, speed):
    """An operating point with the battery current [A] and forward speed [m/s] that advance uses."""
    fields = {f: 0.0 for f in powertrain.OperatingPoint.__dataclass_fields__}
    return powertrain.OperatingPoint(**{**fields, "battery_current": current, "forward_speed": speed,
                                   "ground_speed": speed})


# (used charge [C], reserve reached, battery current [A], step [s]): plain, the reserve rising within
# the step, already reached, no current, the battery emptying within the step and exactly at its end
CASES = [(0.0, False, 15.27, 1.0), (0.79 * CAPACITY, False, 20.0, 500.0), (0.85 * CAPACITY, True, 20.0, 10.0),
         (100.0, False, 0.0, 5.0), (0.99 * CAPACITY, True, 15.0, 100.0), (CAPACITY - 30.0, True, 15.0, 2.0)]


@pytest.mark.parametrize("used, reached, current, step", CASES)
def test_one_flight_steps_as_an_array_of_one(used, reached, current, step):
    state = flight.FlightState(used_charge=used, distance=10.0, reserve_reached=reached)
    one, one_events = flight.advance(SPEC, state, _point(current, 8.0), step, 3.0)
    many_state = flight.FlightState(used_charge=np.array([used, used]), distance=np.array([10.0, 10.0]),
                                    reserve_reached=np.array([reached, reached]), empty=np.array([False, False]))
    many, many_events = flight.advance(SPEC, many_state, _point(np.array([current] * 2), np.array([8.0] * 2)),
                                       step, 3.0)
    for name in ("used_charge", "distance", "reserve_reached", "empty"):
        assert list(getattr(many, name)) == [getattr(one, name)] * 2, name
    for name in ("reserve_at", "empty_at"):
        x, ys = getattr(one_events, name), getattr(many_events, name)
        assert all((math.isnan(x) and math.isnan(y)) or x == y for y in ys), name
    assert isinstance(one.used_charge, float) and isinstance(one.reserve_reached, bool)  # saved states are JSON


def test_the_reserve_and_the_emptying_times_are_interpolated_in_the_step():
    reserve = 0.2 * CAPACITY  # Tables II-V: C_min = 0.2 C_b
    state = flight.FlightState(used_charge=CAPACITY - reserve - 15.0)  # 15 C above the reserve
    new, events = flight.advance(SPEC, state, _point(3.0, 0.0), 10.0, 100.0)
    assert new.reserve_reached and events.reserve_at == pytest.approx(105.0, rel=1e-12)  # 15 C at 3 A
    new, events = flight.advance(SPEC, flight.FlightState(used_charge=CAPACITY - 6.0), _point(3.0, 2.0), 10.0)
    assert new.empty and new.used_charge == CAPACITY and events.empty_at == pytest.approx(2.0, rel=1e-12)
    assert new.distance == pytest.approx(4.0, rel=1e-12)  # flown until empty only
