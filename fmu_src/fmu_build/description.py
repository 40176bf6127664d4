"""What every modelDescription the builders write shares: the unit definitions, a variable's range, the content
GUID (``slave``, ``native`` for FMI 2 and FMI 3, and ``system`` write theirs with these)."""
import hashlib
import uuid
from xml.etree import ElementTree as ET

BASE_UNITS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
UNBOUNDED = 1e300  # a bound at or beyond this is none: no min or max is written


def unit_definitions(names, units):
    """<UnitDefinitions> of the units ``names``, each's BaseUnit from ``units`` {name: {base unit: exponent,
    "factor", "offset"}} (``interface.UNITS``'s form)."""
    element = ET.Element("UnitDefinitions")
    for name in sorted(names):
        spec = dict(units[name])
        base = {k: str(spec[k]) for k in BASE_UNITS if k in spec}
        for key in ("factor", "offset"):
            if key in spec:
                base[key] = repr(float(spec[key]))
        ET.SubElement(ET.SubElement(element, "Unit", name=name), "BaseUnit", base)
    return element


def range_attributes(kind, low, high):
    """{"min", "max"} of a Real (repr of the double) or an Integer, for the bounds that are given and finite."""
    if kind not in ("Real", "Integer"):
        return {}
    text = (lambda x: repr(float(x))) if kind == "Real" else (lambda x: str(int(x)))
    return {key: text(bound) for key, bound in (("min", low), ("max", high))
            if bound is not None and abs(bound) < UNBOUNDED}


def with_content_guid(root):
    """The modelDescription ``root`` (indented) as a document, its guid derived from its content: the same sources
    give the same GUID, and another FMU another."""
    root.set("guid", "{00000000-0000-0000-0000-000000000000}")
    ET.indent(root)
    content = ET.tostring(root, encoding="unicode")
    root.set("guid", "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, hashlib.sha256(content.encode()).hexdigest())) + "}")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"
