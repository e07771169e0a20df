"""The kernels compiled ahead of time (pads_models.jit_compile, issue 22): every kernel module
is compiled, the checkout's compiled module is current, it gives numba's JIT's bits on the
arguments the analyses pass, and a call it cannot take (arguments of other types, a module
changed since it was built, ``PADS_JIT=1``) goes through the JIT with the same result.  That
an analysis on them imports no numba: tests/test_startup.py."""

from __future__ import annotations

import os
import re
import shutil
import sysconfig
from pathlib import Path

import numpy as np
import pytest

from pads_models import jit, jit_compile
from pads_models.hardware import vehicle

from .conftest import ROOT

# a short run of every analysis that calls kernels: each entry point's arguments are recorded
RUNS = (
    ("simulate", "--runs", "2", "--duration", "10 min"),
    ("covariance", "--set", "run.duration=20 min"),
    ("servo-design", "--analysis", "anomalies"),
    ("flight-software", "--analysis", "roundoff"),
    ("budget", "--set", "update_interval=10 min", "--set", "computation.arithmetic=float32"),
)


def test_every_module_with_kernels_is_compiled():
    defining = {
        ".".join(path.relative_to(ROOT).with_suffix("").parts)
        for path in (ROOT / "pads_models").rglob("*.py")
        if re.search(r"^@njit", path.read_text(), re.M)
    }
    assert defining == set(jit_compile.MODULES)
    assert {k.__module__ for k in jit_compile.entries()} == defining


CAN_COMPILE = bool(shutil.which(os.environ.get("CC", "cc")) or shutil.which("gcc")) and (
    Path(sysconfig.get_paths()["include"], "Python.h").exists()
)  # what numba.pycc needs: a C compiler and Python's headers
needs_compiled = pytest.mark.skipif(
    not CAN_COMPILE and not jit_compile.target().exists(),
    reason="no C compiler or Python headers: the kernels were not compiled ahead of time "
    "(numba's JIT runs them)",
)


@needs_compiled
def test_the_checkout_has_its_kernels_compiled_as_they_are():
    """scripts/dev.py compiles them; after a kernel's module changed, run
    ``python -m pads_models.jit_compile`` (the kernels run through numba's JIT meanwhile)."""
    stale = [k.__name__ for k in jit_compile.entries() if not k.compiled()]
    assert not stale, f"out of date: {stale}; run python -m pads_models.jit_compile"


@pytest.fixture(scope="module")
def calls(tmp_path_factory):
    """(kernel, arguments) of the first call of every entry point in RUNS."""
    from .conftest import Pads

    recorded, call = {}, jit.Kernel.__call__

    def record(kernel, *args, **kwargs):
        if kernel.signature and kernel.__qualname__ not in recorded:
            recorded[kernel.__qualname__] = (kernel, [np.copy(a) for a in args])
        return call(kernel, *args, **kwargs)

    pads = Pads(tmp_path_factory.mktemp("db"))
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(jit.Kernel, "__call__", record)
        for args in RUNS:
            result = pads(*args, "--no-save")
            assert result.exit_code == 0, (args, result.stderr)
    return recorded


@needs_compiled
def test_the_compiled_kernels_release_the_gil():
    """Each compiled entry point lets other threads run while it runs (numba's wrapper with
    ``release_gil``, which ``jit_compile`` asks of pycc; servo-design runs its analyses in two
    threads on it): the module calls PyEval_SaveThread, which only that wrapper does."""
    assert b"PyEval_SaveThread" in jit_compile.target().read_bytes()


def test_a_new_recipe_makes_the_compiled_kernels_out_of_date(monkeypatch):
    kernel = vehicle._truth_kernel
    before = jit.fingerprint(kernel)
    monkeypatch.setattr(jit, "RECIPE", jit.RECIPE + b"another\n")
    assert jit.fingerprint(kernel) != before


def _after(function, args) -> list[bytes]:
    """Every argument's bytes after ``function`` ran on copies of them."""
    copies = [np.copy(a) for a in args]
    function(*[c if c.ndim else c[()] for c in copies])
    return [c.tobytes() for c in copies]


def test_every_entry_point_is_called_by_an_analysis(calls):
    assert set(calls) == {k.__qualname__ for k in jit_compile.entries()}


@needs_compiled
@pytest.mark.parametrize("name", [k.__qualname__ for k in jit_compile.entries()])
def test_the_compiled_kernel_gives_the_bits_of_numbas_jit(calls, name):
    kernel, args = calls[name]
    scalars = [a.item() if a.ndim == 0 else a for a in args]
    assert kernel.conforms(scalars)
    assert _after(kernel.compiled(), args) == _after(kernel.dispatcher(), args)


def _truth_arguments(n_runs=3, n_t=50):
    rng = np.random.default_rng(7)
    t = np.arange(n_t) * 0.2
    p = np.tile([0.0, 0.0, 0.0, 1.0], (n_t, 1))
    phase = rng.random((n_runs, 3))
    return [t, p, 1e-4, 1e-3, phase, np.empty((n_runs, n_t, 4)), np.empty((n_runs, n_t - 1, 3))]


@pytest.mark.parametrize(
    "change",
    [
        lambda a: a.__setitem__(1, np.asfortranarray(np.tile(a[1][:, :1], (1, 4)))),  # layout
        lambda a: a.__setitem__(0, a[0].astype(np.float32)),  # dtype
        lambda a: a.__setitem__(4, a[4][None]),  # dimensions
        lambda a: a.__setitem__(2, True),  # a bool for a float
        lambda a: a[5].setflags(write=False),  # an output that cannot be written
        lambda a: a.pop(),  # too few
    ],
    ids=["layout", "dtype", "ndim", "bool", "read-only output", "count"],
)
def test_arguments_of_other_types_are_refused_by_the_compiled_version(change):
    args = _truth_arguments()
    assert vehicle._truth_kernel.conforms(args)
    change(args)
    assert not vehicle._truth_kernel.conforms(args)


@needs_compiled
def test_a_call_the_compiled_version_cannot_take_goes_through_numba():
    """A Fortran-ordered attitude (the compiled version would read it as C-ordered) gives
    the result of the same values C-ordered."""
    args = _truth_arguments()
    vehicle._truth_kernel(*args)
    fortran = [*args[:1], np.asfortranarray(args[1]), *args[2:5]]
    fortran += [np.empty_like(args[5]), np.empty_like(args[6])]
    vehicle._truth_kernel(*fortran)
    assert np.array_equal(fortran[5], args[5]) and np.array_equal(fortran[6], args[6])


@needs_compiled
def test_a_kernel_whose_module_changed_is_not_run_compiled(monkeypatch):
    kernel = jit.Kernel(vehicle._truth_kernel._function, {}, vehicle._truth_kernel.signature)
    assert kernel.compiled() is not None
    monkeypatch.setattr(jit, "fingerprint", lambda k: 0)
    assert jit.Kernel(kernel._function, {}, kernel.signature).compiled() is None
    monkeypatch.undo()
    monkeypatch.setenv("PADS_JIT", "1")
    assert jit.Kernel(kernel._function, {}, kernel.signature).compiled() is None


@pytest.mark.parametrize("bad", ["f4[:]", "out f8", "f8[:", "f8[::1]x", ""])
def test_a_signature_that_is_not_a_type_is_refused(bad):
    with pytest.raises(ValueError, match="kernel signature"):
        jit.parse_signature(f"f8, {bad}")


def test_the_numba_signature_is_c_contiguous_and_void():
    assert jit.numba_signature("f8[:], i8, out b1[:,:,:]") == "void(f8[::1], i8, b1[:, :, ::1])"


def test_a_failed_compilation_is_said_and_leaves_the_jit(monkeypatch, capsys):
    """Without a C compiler (numba.pycc raises), the build says so in one line and exits 1;
    scripts/dev.py goes on, and the kernels compile on first use."""

    def fail(path):
        raise OSError("cc: not found")

    monkeypatch.setattr(jit_compile, "current", lambda: False)
    monkeypatch.setattr(jit_compile, "compile_kernels", fail)
    assert jit_compile.main([]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err[-1] == "the kernels could not be compiled: OSError: cc: not found"
    assert jit_compile.main(["--check"]) == 1
