"""Each FMU's folder in fmu_src (``fmu_src/<model identifier>/``: its config.h and C, its README.md and reference.toml;
the examples' FMUs share ``fmu_src/fmu_examples/``) and its description, by model identifier: what ``validation.delivery``
writes beside an FMU from."""
import fmu_examples

from . import SOURCES, native, rotors, system


def folder_of(identifier):
    """fmu_src/<identifier>: an FMU's folder (its config.h and C, its README.md, its reference.toml)."""
    return SOURCES / identifier


def described(identifier):
    """The :class:`~.description.Fmu` of the FMU with this model identifier, as its native build describes it."""
    if identifier in fmu_examples.MODELS:
        return system.description(identifier)
    return {native.IDENTIFIER: native.native_description, rotors.IDENTIFIER: rotors.description}[identifier]()
