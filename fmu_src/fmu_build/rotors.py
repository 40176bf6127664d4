"""Build the rotor-level FMU, ``MulticopterRotors``: the propulsion chain's C model (``fmu_src/model/model.c``) per rotor,
each rotor's speed a continuous state, one shared battery; FMI 2.0 (``build/native/``) or FMI 3.0 (``build/fmi3/``),
Co-Simulation and Model Exchange, linux64, win64 where the cross-compiler is, and the sources.

Its variables, states and dependencies are its folder's (``fmu_src/MulticopterRotors/__init__.py``): the propulsion
FMU's parameters under the same names, then the rotors' own, a throttle, an axial and an edgewise speed per rotor,
and each rotor's and the pack's outputs. The glue is every native FMU's (``native.py``: ``package``); the rotor model
and policy are ``fmu_src/MulticopterRotors/`` with ``fmu_src/chain/``, which it shares with the propulsion FMU.

Usage: python -m fmu_build.rotors [DEST.fmu] [--fmi3]
"""
import sys
from pathlib import Path

import MulticopterRotors
from multicopter import __version__, interface, messages

from . import ROOT, native
from .description import LOG_CATEGORIES, Fmu, guid_of, model_description

IDENTIFIER = MulticopterRotors.IDENTIFIER
FOLDERS = ("model", "chain", IDENTIFIER)  # in fmu_src/: the chain in C, the chain FMUs' shared policy, its own
COMPILED = ("model.c", "variables.c", "rotors.c", "chain.c")
DEFAULT_DEST = {2: ROOT / "build" / "native" / f"{IDENTIFIER}.fmu", 3: ROOT / "build" / "fmi3" / f"{IDENTIFIER}.fmu"}


def _offset(v):
    """Where rotors.c finds a variable: an output in the rotors' point or the pack's outputs, a rotor's parameter in
    Rotors, an input in RotorInputs, a vehicle parameter's field in Propulsion."""
    member = v.field if v.index is None else f"{v.field}[{v.index}]"
    if v.causality == "output":
        source = "SOURCE_FLIGHT" if v.field in ("remaining_capacity", "state_of_charge", "remaining_endurance",
                                                "charge_drawn", "reserve_reached") else "SOURCE_POINT"
        return source, f"offsetof({'FlightOutputs' if source == 'SOURCE_FLIGHT' else 'RotorsPoint'}, {member})"
    if v.causality == "input":
        return "SOURCE_INPUTS", f"offsetof(RotorInputs, {member})"
    if v.field in ("inertia", "direction"):
        return "SOURCE_ROTORS", f"offsetof(Rotors, {member})"
    return "SOURCE_NONE", (f"offsetof(Propulsion, {member})" if v.field and v.name in interface.BY_NAME else "0")


def description():
    """The rotor-level FMU as its modelDescription says it."""
    return Fmu(IDENTIFIER, MulticopterRotors.DESCRIPTION, "multicopter-fmu fmu_build.rotors",
               MulticopterRotors.VARIABLES, interface.UNITS, native.glue_interfaces(model_exchange=True),
               author=interface.AUTHOR, version=__version__, sources=native.glued(COMPILED),
               log_categories=LOG_CATEGORIES, experiment=MulticopterRotors.EXPERIMENT, states=MulticopterRotors.STATES,
               indicators=interface.INDICATORS, feedthrough=MulticopterRotors.feedthrough())


def build(dest=None, fmi_version=2, cc=None):
    """Build the rotor-level FMU (FMI 2 or 3) at ``dest``; returns (path, what was left out and how to add it)."""
    dest = Path(dest or DEFAULT_DEST[fmi_version]).resolve()
    fmu = description()
    guid = guid_of(model_description(fmu, 2))
    head, body = native.chain_variables(fmu, ("SOURCE_POINT", "SOURCE_FLIGHT", "SOURCE_ROTORS", "SOURCE_INPUTS"))
    header, source = native.variable_table(fmu, guid, ("rotor.h",), head, body, _offset)
    files = native.folder_sources(*FOLDERS)
    files.update({"variables.h": header, "variables.c": source, "sizes.h": native.sizes_header(),
                  "messages.h": messages.c_header()})
    return native.package(fmu, files, dest, fmi_version, cc)


def main(argv):
    return native.command_line(argv, "fmu_build.rotors", "Build the rotor-level FMU MulticopterRotors: FMI 2.0 or, with "
                               "--fmi3, FMI 3.0 (Co-Simulation and Model Exchange), linux64, win64 where the "
                               "cross-compiler is, and the sources.", build, (DEFAULT_DEST[2], DEFAULT_DEST[3]))


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
