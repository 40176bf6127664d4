"""Write a closed-loop example's SSP package: python -m validation.closed_loop {altitude_hold,quadrotor} FMU [DEST]."""
import argparse
import sys
from pathlib import Path

from . import altitude_hold, quadrotor

# each example: its module, the FMU it is given, and the make target that builds that FMU
EXAMPLES = {"altitude_hold": (altitude_hold, "the propulsion FMU (FMI 2.0, e.g. build/native/MulticopterPropulsion.fmu)",
                              "make native builds build/native/MulticopterPropulsion.fmu"),
            "quadrotor": (quadrotor, "the rotor-level FMU (FMI 2.0, e.g. build/native/MulticopterRotors.fmu)",
                          "make rotors builds build/native/MulticopterRotors.fmu")}


def main(argv=None):
    cli = argparse.ArgumentParser(prog="python -m validation.closed_loop",
                                  description="Write a closed-loop example's SSP package: altitude_hold (the "
                                              "propulsion FMU given, the vertical-dynamics and altitude-controller "
                                              "FMUs built now) or quadrotor (the rotor-level FMU given, the "
                                              "rigid-body and flight-controller FMUs built now).")
    cli.add_argument("example", choices=list(EXAMPLES))
    cli.add_argument("fmu", help="; ".join(f"{name}: {text}" for name, (_, text, _) in EXAMPLES.items()))
    cli.add_argument("dest", nargs="?", help="the package to write (default: "
                     + ", ".join(f"{m.PACKAGE.relative_to(m.ROOT)}" for m, _, _ in EXAMPLES.values()) + ")")
    args = cli.parse_args(argv)
    module, _, builds = EXAMPLES[args.example]
    if not Path(args.fmu).is_file():
        cli.error(f"fmu: no file {args.fmu} ({builds})")
    print(module.write_package(Path(args.fmu), Path(args.dest or module.PACKAGE)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
