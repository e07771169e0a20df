"""Ahead-of-time compilation of the kernels (``pads_models.jit``) into the extension module
``pads_models._kernels``, with numba's ``pycc``: run when pads is installed
(``scripts/dev.py``; the wheel carries the module), or by hand after a kernel changed:

    python -m pads_models.jit_compile            # build it if missing or out of date
    python -m pads_models.jit_compile --check    # exit 1 if it is

Each entry point (a kernel with a signature) is exported under ``jit.export_name`` with a
``<name>__fingerprint`` function returning ``jit.fingerprint``, by which a kernel knows its
compiled version is current.  The module is written beside, then renamed into place.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import sysconfig
import tempfile
import time
from pathlib import Path

from pads_models import jit

MODULES = (  # every module that defines kernels
    "pads_models.hardware.vehicle",
    "pads_models.hardware.gyro",
    "pads_models.flight.gyro_reference",
    "pads_models.flight.arithmetic",
    "pads_models.analyses.covariance",
    "pads_models.analyses.servo.friction",
)
NAME = "_kernels"


def target() -> Path:
    """The compiled module's file in the package."""
    return Path(jit.__file__).with_name(NAME + sysconfig.get_config_var("EXT_SUFFIX"))


def entries() -> list[jit.Kernel]:
    """The entry points of every kernel module, in order."""
    for module in MODULES:
        importlib.import_module(module)
    return [k for k in jit._kernels if k.signature]


def current() -> bool:
    """Whether the compiled module exists and holds every entry point as it is now."""
    return all(k.compiled() for k in entries())


def compile_kernels(path: Path) -> float:
    """Compile every entry point into the extension module at ``path``; the seconds taken."""
    from numba.pycc import CC, compiler

    start = time.perf_counter()
    kernels = entries()
    jit._build()  # the helpers become dispatchers, which the entry points call
    with tempfile.TemporaryDirectory(dir=path.parent, prefix=".kernels-") as tmp:
        cc = CC(NAME)
        cc.output_dir, cc.output_file = tmp, path.name
        for kernel in kernels:
            name, value = jit.export_name(kernel), jit.fingerprint(kernel)
            cc.export(name, jit.numba_signature(kernel.signature))(kernel._function)
            cc.export(name + "__fingerprint", "i8()")(_constant(value))
        flags, compiler.Flags = compiler.Flags, _releasing_gil(compiler.Flags)
        try:
            cc.compile()
        finally:
            compiler.Flags = flags
        os.replace(Path(tmp, path.name), path)
    return time.perf_counter() - start


def _releasing_gil(flags: type) -> type:
    """pycc's compile flags with the GIL released while a kernel runs, as ``jit.njit`` asks
    numba's JIT: pycc has no option for it, and builds its flags from this class."""

    class Flags(flags):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self.release_gil = True

    return Flags


def _constant(value: int):
    """A function of no argument returning ``value`` (numba freezes it into the code)."""
    return lambda: value


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m pads_models.jit_compile")
    parser.add_argument("--check", action="store_true", help="exit 1 if out of date")
    parser.add_argument("--force", action="store_true", help="build even if current")
    args = parser.parse_args(argv)
    if not args.force and current():
        return 0
    if args.check:
        print(f"{target()}: missing or out of date", file=sys.stderr)
        return 1
    print("compiling the kernels (once per install)", file=sys.stderr)
    try:
        seconds = compile_kernels(target())
    except Exception as exc:  # no C compiler, a numba without pycc: said, not raised
        print(f"the kernels could not be compiled: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    print(f"compiled the kernels into {target()} in {seconds:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
