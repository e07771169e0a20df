"""servo.lti against python-control and scipy.signal as independent references: the servo
study's own loops (Tables 3-8/3-9 rows, the designs compared, the bending cases, the
synthesised loops), random stable and unstable rational loops, integrators, loops without a
phase or a gain crossover; the closed-loop poles, tf2ss and the Butterworth low-pass.  The
product itself imports neither library (last test).

Tolerances: margins and crossover frequencies 1e-9 relative (gain margin, frequencies) and
1e-7 deg (phase margin); coefficients of the arithmetic 1e-12 relative; closed-loop poles
1e-9 relative to max(1, |p|); tf2ss and Butterworth coefficients 1e-14 relative.
"""

import math
import subprocess
import sys
from dataclasses import astuple

import control
import numpy as np
import pytest
import scipy.signal

import pads_models as pads
from pads_models.analyses.servo import loop as servo
from pads_models.analyses.servo import synthesis
from pads_models.analyses.servo.bending import rate_loop
from pads_models.analyses.servo.lti import (
    S,
    TransferFunction,
    butterworth,
    crossings,
    feedback,
    stability_margins,
    tf2ss,
)

REL = 1e-9  # margins, crossover frequencies, poles
PM_DEG = 1e-7
COEFF = 1e-12  # transfer-function arithmetic
EXACT = 1e-14  # tf2ss, Butterworth

STUDY = pads.load_study("builtin:servo/pads_sta").model


def _control(loop: TransferFunction):
    return control.tf(loop.num, loop.den)


def _position_designs() -> list[tuple[str, servo.Gains, servo.LoopModel]]:
    """(name, gains, loop model) of each position loop of the study: the Table 3-8/3-9 rows
    and the designs without rate feedback (ideal lead) they are compared with."""
    t = STUDY.tables
    out = [
        (
            f"table KT={case.rate_gain:.3g} wn={wn:g}",
            servo.gains_with_rate_feedback(
                t.inertia, case.rate_gain, wn, t.damping_ratio, case.lead_time_constant
            ),
            STUDY.loop.model(),
        )
        for case in t.cases
        for wn in t.natural_frequencies
    ]
    return out + [
        (
            f"no rate feedback wn={wn:g}",
            servo.gains_without_rate_feedback(t.inertia, wn, t.damping_ratio),
            STUDY.loop.model(math.inf),
        )
        for wn in t.natural_frequencies
    ]


POSITION = _position_designs()


def _study_loops() -> dict[str, TransferFunction]:
    """Every loop the servo study analyses, by name."""
    out = {name: servo.loop_transfer(g, STUDY.tables.inertia, model) for name, g, model in POSITION}
    bending = STUDY.bending.model()
    for c in STUDY.bending.cases:
        out[f"bending {c.case().id}"] = rate_loop(bending, c.case())
    s = STUDY.synthesis
    for wn, bwt in [(20.0, 60.0), (26.9, 60.0), (10.0, 30.0)]:
        out[f"synthesis wn={wn:g} BWT={bwt:g}"] = synthesis.loop_transfer(
            wn, bwt, STUDY.loop.model(s.lead_ratio), s.filters()
        )
    return out


def _random_loop(rng) -> TransferFunction:
    """k N(s)/(s^m D(s)): real and complex poles and zeros over four decades, either side
    of the imaginary axis, up to two integrators, relative degree >= 0."""

    def roots(n):
        out = []
        while len(out) < n:
            w = 10.0 ** rng.uniform(-1.0, 2.0)
            if n - len(out) >= 2 and rng.random() < 0.5:
                zeta = rng.uniform(-0.2, 0.9)
                re, im = -zeta * w, w * math.sqrt(1.0 - zeta * zeta)
                out += [complex(re, im), complex(re, -im)]
            else:
                out.append(w * (-1.0 if rng.random() < 0.8 else 1.0))
        return out

    n_poles = int(rng.integers(1, 7))
    integrators = int(rng.integers(0, 3)) if n_poles < 6 else 0
    zeros = roots(int(rng.integers(0, n_poles + integrators + 1)))
    den = np.polymul(np.real(np.poly(roots(n_poles))), [1.0] + [0.0] * integrators)
    return TransferFunction(10.0 ** rng.uniform(-2.0, 3.0) * np.real(np.poly(zeros)), den)


RANDOM = [_random_loop(np.random.default_rng(seed)) for seed in range(200)]
SPECIAL = {
    "integrator": 1 / S,  # PM 90 at 1, no GM
    "double integrator": 4 / S**2,  # PM 0 at 2
    "type 1, second order": 10 / (S * (S + 1)),  # no phase crossover
    "type 1, third order": 2 / (S * (S + 1) * (S + 2)),  # GM 3 at sqrt(2)
    "type 2 with lead": 5 * (S + 1) / (S**2 * (0.1 * S + 1)),
    "first order": TransferFunction((3.0,), (1.0, 1.0)),  # GM inf
    "below 0 dB everywhere": TransferFunction((0.1,), (1.0, 1.0)),  # no gain crossover
    "negative DC gain": TransferFunction((-2.0,), (1.0, 1.0)),  # phase crossover at w = 0
    "unstable pole": 5 / ((S - 1) * (S + 10)),
    "non-minimum phase zero": 2 * (1 - S) / (S * (S + 3)),
    "biproper": (S + 2) / (3 * S + 1) / S,
    "resonance": 50 / (S * (S**2 / 400**2 + 0.006 * S / 400 + 1)),
}
ALL = {**_study_loops(), **SPECIAL, **{f"random {i}": g for i, g in enumerate(RANDOM)}}


def _close(a, b, rel=REL):
    a, b = np.atleast_1d(np.asarray(a, dtype=float)), np.atleast_1d(np.asarray(b, dtype=float))
    assert a.shape == b.shape, (a, b)
    assert np.array_equal(np.isnan(a), np.isnan(b)) and np.array_equal(np.isinf(a), np.isinf(b))
    finite = np.isfinite(a)
    np.testing.assert_allclose(a[finite], b[finite], rtol=rel, atol=0.0)
    assert np.array_equal(a[~finite & ~np.isnan(a)], b[~finite & ~np.isnan(b)])


@pytest.mark.parametrize("name", list(ALL))
def test_stability_margins_as_python_control(name):
    loop = ALL[name]
    gm, pm, _, wpc, wgc, _ = control.stability_margins(_control(loop))
    m = stability_margins(loop)
    _close(m.gain_margin, gm)
    _close(m.phase_crossover_rad_per_s, wpc)
    _close(m.gain_crossover_rad_per_s, wgc)
    if math.isinf(pm):
        assert math.isinf(m.phase_margin_deg)
    else:
        assert m.phase_margin_deg == pytest.approx(pm, abs=PM_DEG)


@pytest.mark.parametrize("name", list(ALL))
def test_every_crossing_as_python_control(name):
    loop = ALL[name]
    gm, pm, _, wpc, wgc, _ = control.stability_margins(_control(loop), returnall=True)
    c = crossings(loop)
    _close(c.phase_crossover_rad_per_s, wpc)
    _close(c.gain_margin, gm)
    _close(c.gain_crossover_rad_per_s, wgc)
    np.testing.assert_allclose(c.phase_margin_deg, pm, rtol=0.0, atol=PM_DEG)


@pytest.mark.parametrize("name", list(ALL))
def test_closed_loop_poles_as_python_control(name):
    loop = ALL[name]
    ours = feedback(loop).poles()
    theirs = control.poles(control.feedback(_control(loop), 1))
    assert len(ours) == len(theirs)
    for p in ours:  # each pole of ours has a match, used once
        i = int(np.argmin(np.abs(theirs - p)))
        assert abs(theirs[i] - p) <= REL * max(1.0, abs(p)), (p, theirs)
        theirs = np.delete(theirs, i)


def test_the_study_loops_have_the_expected_crossings():
    """Not vacuous: the study's loops include no phase crossover (gm = inf), several
    crossings (the bending resonance) and unstable closed loops."""
    loops = _study_loops()
    margins = {n: stability_margins(g) for n, g in loops.items()}
    assert any(math.isinf(m.gain_margin) for m in margins.values())
    assert max(len(crossings(g).gain_crossover_rad_per_s) for g in loops.values()) >= 3
    assert any(np.max(feedback(g).poles().real) > 0 for g in loops.values())
    assert sum(math.isinf(stability_margins(g).gain_margin) for g in RANDOM) >= 10
    assert sum(math.isinf(stability_margins(g).phase_margin_deg) for g in RANDOM) >= 10


def test_special_loops_by_hand():
    assert astuple(stability_margins(SPECIAL["integrator"])) == pytest.approx(
        (math.inf, 90.0, math.nan, 1.0), nan_ok=True
    )
    m = stability_margins(SPECIAL["type 1, third order"])
    assert (m.gain_margin, m.phase_crossover_rad_per_s) == pytest.approx((3.0, math.sqrt(2)))
    m = stability_margins(SPECIAL["double integrator"])
    assert (m.phase_margin_deg, m.gain_crossover_rad_per_s) == pytest.approx((0.0, 2.0), abs=1e-12)
    m = stability_margins(SPECIAL["negative DC gain"])
    assert (m.gain_margin, m.phase_crossover_rad_per_s) == (0.5, 0.0)


def test_a_touching_gain_is_a_crossing():
    """|L| = 4/|5 - w^2 + 2jw| touches 1 at w = sqrt(3) (|N|^2 - |D|^2 = -(w^2 - 3)^2), and
    (sqrt(3)/2)/|1 - w^2 + jw| at 1/sqrt(2): the double root, which rounding splits into a
    close pair (real or complex: python-control misses the second), is one crossing
    counted twice."""
    for k, den, w in [
        (4.0, (1.0, 2.0, 5.0), math.sqrt(3)),
        (math.sqrt(3) / 2, (1.0, 1.0, 1.0), math.sqrt(0.5)),
    ]:
        loop = TransferFunction((k,), den)
        c = crossings(loop)
        np.testing.assert_allclose(c.gain_crossover_rad_per_s, [w, w], rtol=1e-9)
        np.testing.assert_allclose(
            np.abs(loop.frequency_response(c.gain_crossover_rad_per_s)), 1.0, rtol=1e-12
        )


# --------------------------------------------------------------------------- arithmetic


def _same(ours: TransferFunction, theirs):
    num, den = theirs.num[0][0], theirs.den[0][0]
    assert len(ours.num) == len(num) and len(ours.den) == len(den), (ours, theirs)
    np.testing.assert_allclose(ours.num, num, rtol=COEFF, atol=0.0)
    np.testing.assert_allclose(ours.den, den, rtol=COEFF, atol=0.0)


@pytest.mark.parametrize("seed", range(20))
def test_arithmetic_as_python_control(seed):
    a, b = RANDOM[seed], RANDOM[seed + 100]
    ca, cb = _control(a), _control(b)
    for ours, theirs in [
        (a * b, ca * cb),
        (a / b, ca / cb),
        (a + b, ca + cb),
        (a - b, ca - cb),
        (-a, -ca),
        (a**3, ca**3),
        (a**-2, ca**-2),
        (a**0, ca**0),
        (2.5 * a, 2.5 * ca),
        (a * 2.5, ca * 2.5),
        (a / 2.5, ca / 2.5),
        (2.5 / a, 2.5 / ca),
        (2.5 + a, 2.5 + ca),
        (a - 1, ca - 1),
        (1 - a, 1 - ca),
        (feedback(a), control.feedback(ca, 1)),
        (feedback(a, b), control.feedback(ca, cb)),
        (feedback(a, 0.5), control.feedback(ca, 0.5)),
        ((a * b / b).minreal(), (ca * cb / cb).minreal()),
    ]:
        _same(ours, theirs)
    s = np.array([0.3j, 2.0 + 1.0j, -1.0 + 40.0j, 700.0j])
    np.testing.assert_allclose(a(s), ca(s), rtol=COEFF)
    np.testing.assert_allclose(a.frequency_response(s.imag), ca(1j * s.imag), rtol=COEFF)
    np.testing.assert_allclose(
        np.sort_complex(a.zeros()), np.sort_complex(control.zeros(ca)), rtol=COEFF
    )


@pytest.mark.parametrize("name, g, model", POSITION, ids=[p[0] for p in POSITION])
def test_the_position_loop_is_python_controls_minreal(name, g, model):
    """loop_transfer as the product built it with python-control before: minreal of the
    product of the PI, the error filter and the plant."""
    inertia = STUDY.tables.inertia
    k, ki = g.position_gain_N_m_per_rad, g.integral_gain_per_s
    (en, ed), (fn, fd) = servo.error_filter(g, model), servo.rate_filter(model)
    s = control.tf("s")
    plant = control.tf(fd, 1.0) / (
        s * (inertia * s * control.tf(fd, 1.0) + g.rate_gain_N_m_s * control.tf(fn, 1.0))
    )
    theirs = control.minreal(
        control.tf([k, k * ki], [1.0, 0.0]) * control.tf(en, ed) * plant, verbose=False
    )
    _same(servo.loop_transfer(g, inertia, model), theirs)


def test_power_refuses_a_fraction():
    with pytest.raises(TypeError):
        S**0.5


# --------------------------------------------------------------------------- realisations


def _filters():
    t, loop = STUDY.tables, STUDY.loop.model()
    out = [
        servo.rate_filter(loop),
        ((2.0,), (4.0,)),
        ((1.0, 3.0, 2.0), (2.0, 1.0, 5.0)),
        ((1.0,), (1.0, 0.0)),
        ((0.5, 0.0, 1.0), (1.0, 0.2, 3.0, 1.0)),
    ]
    for case in t.cases:
        for wn in t.natural_frequencies:
            g = servo.gains_with_rate_feedback(
                t.inertia, case.rate_gain, wn, t.damping_ratio, case.lead_time_constant
            )
            out.append(servo.error_filter(g, loop))
    out += [(g.num, g.den) for g in RANDOM[:40] if len(g.num) <= len(g.den)]
    return out


@pytest.mark.parametrize("num, den", _filters())
def test_tf2ss_as_scipy(num, den):
    a, b, c, d = tf2ss(num, den)
    sa, sb, sc, sd = scipy.signal.tf2ss(num, den)
    n = len(den) - 1
    if n:
        np.testing.assert_allclose(a, sa, rtol=EXACT, atol=0.0)
        np.testing.assert_allclose(b, sb[:, 0], rtol=EXACT, atol=0.0)
        np.testing.assert_allclose(c, sc[0], rtol=EXACT, atol=0.0)
    else:
        assert a.shape == (0, 0) and b.shape == c.shape == (0,)
    assert d == pytest.approx(float(sd[0, 0]), rel=EXACT)
    for s in (0.1j, 1.0 + 2.0j, 50.0j, 3000.0j):  # C (sI - A)^-1 B + D = num/den
        response = c @ np.linalg.solve(s * np.eye(n) - a, b) + d if n else d
        assert response == pytest.approx(complex(TransferFunction(num, den)(s)), rel=1e-11)


def test_tf2ss_refuses_an_improper_function():
    with pytest.raises(ValueError):
        tf2ss((1.0, 0.0, 0.0), (1.0, 1.0))


@pytest.mark.parametrize("order", range(1, 9))
@pytest.mark.parametrize("cutoff", [1.0, 400.0, 3000.0, 6000.0])
def test_butterworth_as_scipy(order, cutoff):
    ours = butterworth(order, cutoff)
    num, den = scipy.signal.butter(order, cutoff, analog=True)
    np.testing.assert_allclose(ours.num, np.atleast_1d(num), rtol=EXACT, atol=0.0)
    np.testing.assert_allclose(ours.den, den, rtol=EXACT, atol=0.0)
    assert abs(ours(0.0)) == pytest.approx(1.0, rel=1e-13)
    assert abs(ours(1j * cutoff)) == pytest.approx(1 / math.sqrt(2), rel=1e-12)
    np.testing.assert_allclose(np.abs(ours.poles()), cutoff, rtol=1e-9)


# --------------------------------------------------------------------------- imports


def test_the_servo_analyses_import_neither_control_nor_scipy_signal():
    """The whole servo study (every analysis, its text and figures) in a fresh process."""
    code = (
        "import sys, pads_models as pads\n"
        "r = pads.run(pads.load_study('builtin:servo/pads_sta'))\n"
        "r.text(); r.figures(); r.to_dict()\n"
        "bad = [m for m in ('control', 'scipy.signal') if m in sys.modules]\n"
        "assert not bad, f'imported: {bad}'\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
