"""The propulsion FMU as both its builds describe it (``slave``: pythonfmu, Co-Simulation; ``native``: C, Co-Simulation
and Model Exchange, FMI 2 and FMI 3): one :class:`~.description.Fmu` of ``multicopter/interface.py``'s variables, so
that a host can swap one FMU for the other without touching its wiring."""
from multicopter import __version__, interface

from .description import LOG_CATEGORIES, Fmu

IDENTIFIER = "MulticopterPropulsion"
# Model Exchange's continuous states, in the order of the state vector (MulticopterPropulsion/policy.c's get_states), each with the
# variable that is its derivative
STATES = (("charge_drawn", "battery_current"), ("distance", "ground_speed"))
# the event indicators as FMI 3 exposes them (MulticopterPropulsion/policy.c's event_indicators, in order)
INDICATORS = (("reserve_margin", "C", "Event indicator: the charge above the reserve "
               "(initial charge - charge_drawn - reserve); crosses 0 when the reserve is reached"),
              ("charge_margin", "C", "Event indicator: the charge left (initial charge - charge_drawn); "
               "crosses 0 when the battery is empty"))


def description(generation_tool, interfaces, sources=()):
    """The propulsion FMU with these interfaces (``Fmu.interfaces``' form); its states and event indicators where
    it has Model Exchange."""
    exchange = "ModelExchange" in interfaces[2]
    return Fmu(IDENTIFIER, interface.DESCRIPTION, generation_tool, tuple(interface.VARIABLES), interface.UNITS,
               interfaces, author=interface.AUTHOR, version=__version__, sources=tuple(sources),
               log_categories=LOG_CATEGORIES, experiment=interface.DEFAULT_EXPERIMENT,
               states=STATES if exchange else (), indicators=INDICATORS if exchange else ())
