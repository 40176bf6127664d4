"""The propulsion FMU as both its builds describe it (``slave``: pythonfmu, Co-Simulation; ``native``: C, Co-Simulation
and Model Exchange, FMI 2 and FMI 3): one :class:`~.description.Fmu` of ``multicopter/interface.py``'s variables and
``fmu_src/MulticopterPropulsion``'s states, so that a host can swap one FMU for the other without touching its wiring."""
import MulticopterPropulsion
from multicopter import __version__, interface

from .description import LOG_CATEGORIES, Fmu

IDENTIFIER = "MulticopterPropulsion"


def description(generation_tool, interfaces, sources=()):
    """The propulsion FMU with these interfaces (``Fmu.interfaces``' form); its states and event indicators where
    it has Model Exchange."""
    exchange = "ModelExchange" in interfaces[2]
    return Fmu(IDENTIFIER, interface.DESCRIPTION, generation_tool, tuple(interface.VARIABLES), interface.UNITS,
               interfaces, author=interface.AUTHOR, version=__version__, sources=tuple(sources),
               log_categories=LOG_CATEGORIES, experiment=interface.DEFAULT_EXPERIMENT,
               states=MulticopterPropulsion.STATES if exchange else (),
               indicators=interface.INDICATORS if exchange else ())
