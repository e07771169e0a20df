"""The SSU search mode (report Sec. 2.3.1, 4.1.1): raster timing, detection, lock, field."""

import math

import numpy as np
import pytest
from scipy.stats import poisson

from pads_models.flight.tracker_reference import boresight, sensor_axes
from pads_models.hardware import star_search as ss
from pads_models.units import RAD_PER_ARCSEC, RAD_PER_DEG


def test_raster_timing_is_32_by_32_dwells():
    s = ss.SearchConfig()
    assert s.raster_s == pytest.approx(1024 / 1200)
    assert s.acquisition_s == pytest.approx(1024 / 1200 + 0.5)
    assert ss.SearchConfig(raster_steps=16, dwell_s=1e-3).raster_s == pytest.approx(0.256)


def test_counts_follow_the_section_4_1_1_chain():
    # ~850 photoelectrons per 1/1200 s sample at +3.5 Mv (Sec. 4.1.1); 2.512x per magnitude
    mu = ss.mean_counts([3.5, 4.5])
    assert mu[0] == pytest.approx(850, rel=0.01)
    assert mu[0] / mu[1] == pytest.approx(10**0.4)


def test_detection_probability_is_the_poisson_tail():
    s = ss.SearchConfig()
    th = math.ceil(ss.threshold_counts(s))
    for m in (3.5, 4.4, 4.5, 4.6, 5.5):
        mu = float(ss.mean_counts(m, s))
        assert ss.detection_probability(m, s) == pytest.approx(1 - poisson.cdf(th - 1, mu))
    assert ss.detection_probability(3.5, s) > 1 - 1e-12
    assert 0.4 < ss.detection_probability(4.5, s) < 0.6
    assert ss.detection_probability(5.5, s) < 1e-12


def test_beats_probability_is_the_normal_cdf():
    from scipy.special import ndtr

    mu_o = np.array([100.0, 300.0, 320.0, 850.0, 2000.0])
    mu_t = np.array([[300.0], [850.0]])
    expected = ndtr((mu_o - mu_t) / np.sqrt(mu_o + mu_t))
    assert np.allclose(ss.beats_probability(mu_o, mu_t), expected, rtol=1e-12, atol=1e-300)


def test_beats_probability_against_a_monte_carlo():
    rng = np.random.default_rng(3)
    mu_t, mu_o = 300.0, 320.0
    draws = rng.poisson(mu_o, 200_000) > rng.poisson(mu_t, 200_000)
    assert ss.beats_probability(mu_o, mu_t) == pytest.approx(draws.mean(), abs=0.01)
    assert ss.beats_probability(mu_t, mu_t) == pytest.approx(0.5)
    p = ss.wrong_lock_probability(300.0, np.array([320.0, 100.0]), np.array([True, False]))
    assert p == pytest.approx(ss.beats_probability(320.0, 300.0))


def test_field_offsets_are_the_ssu_direction_cosines():
    c = boresight(np.radians(20.0), np.radians(-7.0))
    axes = sensor_axes(np.radians(20.0), np.radians(-7.0))
    d1, d3 = 0.2 * RAD_PER_DEG, -0.1 * RAD_PER_DEG
    u = d1 * axes[0] + math.sqrt(1 - d1**2 - d3**2) * axes[1] + d3 * axes[2]
    o1, o3 = ss.field_offsets(c, u[None, :])
    assert o1[0] == pytest.approx(d1, abs=1e-15) and o3[0] == pytest.approx(d3, abs=1e-15)
    assert ss.in_field(o1, o3)[0]
    far = 0.3 * RAD_PER_DEG
    u2 = far * axes[0] + math.sqrt(1 - far**2) * axes[1]
    assert not ss.in_field(*ss.field_offsets(c, u2[None, :]))[0]


def test_lock_takes_the_largest_pulse_above_threshold():
    counts = np.array([[500.0, 600.0, 100.0], [100.0, 90.0, 80.0], [500.0, 900.0, 10.0]])
    present = np.array([[True, True, True], [True, True, True], [True, False, True]])
    assert ss.lock(counts, present, 300.0).tolist() == [1, -1, 0]


def test_sky_neighbours_finds_stars_within_the_radius_but_not_itself():
    def unit(ra, dec):
        ra, dec = np.radians(ra), np.radians(dec)
        return np.stack([np.cos(dec) * np.cos(ra), np.cos(dec) * np.sin(ra), np.sin(dec)], -1)

    sky = unit(np.array([10.0, 10.2, 10.0, 50.0]), np.array([0.0, 0.0, 0.5, 0.0]))
    nb = ss.sky_neighbours(sky[[0, 3]], sky, 0.354 * RAD_PER_DEG)
    assert sorted(x for x in nb[0] if x >= 0) == [1]
    assert (nb[1] == -1).all()


def test_spiral_covers_the_square_nearest_first():
    s = ss.SearchConfig()
    off = ss.spiral_offsets(1.0 * RAD_PER_DEG, s)
    step = 0.5 * RAD_PER_DEG * 0.9
    assert off[0].tolist() == [0.0, 0.0]
    ring = np.max(np.abs(off), axis=1) / step
    assert np.all(np.diff(np.round(ring)) >= 0)  # rings in order
    assert len(off) == (2 * 2 + 1) ** 2  # rings 0..2 reach past 1 deg
    # every point of the square is in some field
    grid = np.linspace(-1, 1, 41) * RAD_PER_DEG
    gx, gy = np.meshgrid(grid, grid)
    pts = np.stack([gx.ravel(), gy.ravel()], -1)
    covered = (np.abs(pts[:, None, :] - off[None]) <= s.field_half_width_rad + 1e-12).all(-1)
    assert covered.any(1).all()
    assert len(ss.spiral_offsets(0.1 * RAD_PER_DEG, s)) == 1


@pytest.mark.parametrize(
    "kw",
    [
        dict(raster_steps=0),
        dict(dwell_s=0.0),
        dict(retries=-1),
        dict(threshold_magnitude=30.0),
        dict(pattern_overlap=0.9),
        dict(field_half_width_rad=1.0),
    ],
)
def test_search_config_refuses_bad_values(kw):
    with pytest.raises(ValueError, match=next(iter(kw))):
        ss.SearchConfig(**kw)


def test_half_diagonal():
    assert ss.SearchConfig().field_half_diagonal_rad / RAD_PER_ARCSEC == pytest.approx(
        math.degrees(math.asin(math.sqrt(2) * math.sin(math.radians(0.25)))) * 3600
    )
