"""The native batch library: the propulsion chain of the native FMU on whole arrays (``fmu_src/batch/batch.c``), for
sweeps, uncertainty bands and fits (``validation.batch`` loads it).

It is the native propulsion FMU's model without its FMI glue and policy: ``model/model.c``, the FMU's variable table
(``variables.c``, generated from ``multicopter/interface.py`` as for the FMU) and ``batch/batch.c``, compiled with the
FMU's flags (``native.FLAGS``: no FMA contraction, no fast-math), so that every element is what the FMU computes.

``build`` names the library by a hash of everything it is made of (the sources, generated and hand-written, the
compiler and its flags): a library on disk is never stale, and a change of any source builds a new one. The
compilation takes about a second.

Usage: python -m fmu_build.batch [DIRECTORY]  (default: build/batch; prints the library's path)
"""
import hashlib
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from multicopter import messages

from . import ROOT, native

DEFAULT_DIRECTORY = ROOT / "build" / "batch"
COMPILED = ("model.c", "variables.c", "batch.c")
NAME = "multicopter_batch"


class BuildError(RuntimeError):
    """The library could not be compiled: why, and what to do."""


def sources():
    """{name: bytes} of what the library is compiled from."""
    header, body = native.propulsion_variables("batch")  # the token is the FMU's only; the library has none
    files = native.folder_sources("model", "batch")
    generated = {"variables.h": header, "variables.c": body, "sizes.h": native.sizes_header(),
                 "messages.h": messages.c_header()}
    files.update({name: text.encode() for name, text in generated.items()})
    return files


def build(directory=None, cc=None):
    """The library for this machine, compiled into ``directory`` (default build/batch) unless one of the same
    sources, compiler and flags is there already; its path.

    Raises
    ------
    BuildError
        Where it cannot be compiled: no C compiler (``$CC``, default ``cc``), or the compiler failed (its output).
    """
    cc = cc or os.environ.get("CC", "cc")
    files = sources()
    flags = [*native.FLAGS, "-shared", "-fPIC", "-fvisibility=hidden"]
    digest = hashlib.sha256(repr((cc, flags, sorted(files.items()))).encode()).hexdigest()[:16]
    directory = Path(directory or DEFAULT_DIRECTORY)
    library = directory / f"lib{NAME}-{digest}.so"
    if library.exists():
        return library
    directory.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="mcbatch_") as tmp:
        for name, content in files.items():
            (Path(tmp) / name).write_bytes(content)
        output = Path(tmp) / library.name
        try:
            subprocess.run([cc, *flags, "-I", ".", "-o", str(output), *COMPILED, "-lm"], cwd=tmp, check=True,
                           capture_output=True, text=True)
        except FileNotFoundError:
            raise BuildError(f"the native batch library needs a C compiler: {cc!r} (the environment variable CC) "
                               "was not found; install one (apt-get install gcc), or pass --backend python") from None
        except subprocess.CalledProcessError as exc:
            raise BuildError(f"compiling the native batch library failed: {' '.join(exc.cmd)}\n{exc.stdout}"
                               f"{exc.stderr}") from None
        partial = directory / f".{library.name}.{os.getpid()}"
        partial.write_bytes(output.read_bytes())
        os.replace(partial, library)  # atomic: processes building at once each see a whole library
    for old in directory.glob(f"lib{NAME}-*.so"):
        if old != library:
            old.unlink(missing_ok=True)  # of older sources: a process that loaded one keeps its mapping
    return library


def main(argv):
    try:
        print(build(argv[0] if argv else None))
    except BuildError as exc:
        print(f"fmu_build.batch: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
