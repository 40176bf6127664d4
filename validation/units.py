"""Numbers as datasheets give them: a string with a unit ("13 in", "4500 mAh", "3.68 kg", "350 rpm/V"), converted
by pint to the FMU's unit; a plain number keeps meaning the FMU's unit."""
import re

import pint

from multicopter.constants import G

REGISTRY = pint.UnitRegistry()
REGISTRY.define("Ohm = ohm")  # as datasheets (and the FMU) write it: "20 mOhm"
# The FMU's unit names (interface.py) where pint spells them otherwise.
PINT_NAMES = {"m2": "m**2", "Ohm": "ohm", "1/h": "1/hour", "N.m": "N*m", "min": "minute", "mAh": "mA*h", "1": "",
              "": "", "kg.m2": "kg*m**2"}
NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
# Datasheet spellings pint does not read as meant, by the FMU unit they are given for, each read as the unit beside
# it: only where that unit leaves one reading (a "C" of a discharge rate is a C-rating, not a coulomb; "KV" of a
# motor constant is not kilovolts) and never by folding the case of a prefix (mOhm is not MOhm: "MAH" stays refused).
SPELLINGS = {"rpm/V": {"KV": "rpm/V", "Kv": "rpm/V", "kv": "rpm/V", "kV": "rpm/V", "KV/V": "rpm/V"},
             "1/h": {"C": "1/h"},
             "mAh": {"mah": "mAh", "mAH": "mAh", "ah": "Ah", "AH": "Ah"}}


def in_unit(value, unit, what, weight=False):
    """``value`` in ``unit`` (an FMU unit name): a number as it is, a string "NUMBER UNIT" converted.

    Parameters
    ----------
    value : float, int or str
        A number in ``unit``, or e.g. "13 in".
    unit : str
        The FMU's unit (``interface.Variable.unit``), "" for none.
    what : str
        How the value is named in messages, e.g. "[propeller] diameter".
    weight : bool, optional
        A weight [N]: a mass ("3.68 kg") is taken times g = 9.8 m/s2.

    Returns
    -------
    float or int

    Raises
    ------
    ValueError
        Naming ``what``, the value, and what is allowed: an unknown unit, or one of another dimension.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ValueError(f"{what} = {value!r}: a number{_in(unit)} or a string with a unit is required")
    if not isinstance(value, str):
        return value
    match = re.fullmatch(rf"\s*({NUMBER})\s*(.*?)\s*", value)
    if not match:
        raise ValueError(f"{what} = {value!r}: a number and a unit are required, e.g. \"{_example(unit)}\"")
    if not match[2] and unit not in ("", "1"):
        raise ValueError(f"{what} = {value!r}: a unit is required in a string (or a plain number [{unit}]), "
                         f"e.g. \"{_example(unit)}\"")
    written = SPELLINGS.get(unit, {}).get(match[2], match[2])
    try:
        quantity = REGISTRY.Quantity(float(match[1]), written)
    except (pint.errors.UndefinedUnitError, pint.errors.DefinitionSyntaxError, AttributeError, TypeError,
            ValueError, AssertionError):
        raise ValueError(f"{what} = {value!r}: {match[2]!r} is no unit pint knows; {accepted(unit)}") from None
    if weight and quantity.check("[mass]"):
        quantity = quantity * REGISTRY.Quantity(G, "m/s**2")
    try:
        return float(quantity.to(PINT_NAMES.get(unit, unit)).magnitude)
    except pint.errors.DimensionalityError:
        raise ValueError(f"{what} = {value!r}: {match[2]!r} is not a unit of {unit or 'a pure number'}"
                         + (" (or a mass)" if weight else "") + f"; {accepted(unit)}") from None


def accepted(unit):
    """What a string may give for a value in ``unit``: the unit, the datasheet spellings read as it, any unit pint
    converts to it."""
    if unit in ("", "1"):
        return "a pure number is required"
    spellings = [unit] + [s for s in SPELLINGS.get(unit, {}) if s != unit]
    return (f"accepted: {', '.join(repr(s) for s in spellings)}, or any unit pint converts to {unit} "
            f"(e.g. \"{_example(unit)}\")")


def _in(unit):
    return f" [{unit}]" if unit not in ("", "1") else ""


def _example(unit):
    return {"m": "13 in", "mAh": "4500 mAh", "N": "3.68 kg", "rpm/V": "350 rpm/V", "V": "22.2 V", "A": "20 A",
            "Ohm": "20 mOhm", "m/s": "10 m/s"}.get(unit, f"1 {unit}" if unit not in ("", "1") else "0.5")


def unit_option(unit, weight=False):
    """An argparse ``type`` for an option in ``unit`` that takes a plain number or a string with a unit."""
    def parse(text):
        try:
            return float(in_unit(float(text) if re.fullmatch(rf"\s*{NUMBER}\s*", text) else text, unit, "the value",
                                 weight))
        except ValueError as exc:
            import argparse

            raise argparse.ArgumentTypeError(str(exc).replace("the value = ", "")) from None
    parse.__name__ = f"number [{unit}] or a string with a unit"
    return parse
