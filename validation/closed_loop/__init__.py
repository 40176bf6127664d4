"""The closed-loop examples, each an SSP 1.0 package of FMUs (``validation.ssp`` writes and runs them):
``altitude_hold`` (the propulsion FMU, a vertical-dynamics FMU and an altitude controller) and ``quadrotor`` (the
rotor-level FMU, a rigid body in 6 degrees of freedom and a flight controller). ``python -m validation.closed_loop``
writes either package; ``write_example`` is what both do to write theirs."""
import tempfile
from pathlib import Path

from fmu_build import system

from ..ssp.writer import write_ssp, write_ssv


def write_example(dest, name, text, vehicle, component, fmu, built, inline, connections, recorded, stop_time,
                  rotors=False):
    """An example's package at ``dest``: the FMU on the chain ``fmu`` as ``component``, its parameter set the
    vehicle's (``resources/<component>.ssv``; with ``rotors``, the rotor-level FMU's), beside the small FMUs ``built``
    now ({component: FMU name}), with the ``inline`` parameter values, the connections, the connectors recorded and
    the stop time."""
    with tempfile.TemporaryDirectory(prefix=f"mc{name}_") as tmp:
        work = Path(tmp)
        fmus = {component: Path(fmu), **{c: system.build_fmu_of(n, work) for c, n in built.items()}}
        ssv = write_ssv(vehicle, work / f"{component}.ssv", rotors=rotors)
        return write_ssp(dest, name, text, fmus, {component: ssv}, inline, connections, recorded, stop_time)
