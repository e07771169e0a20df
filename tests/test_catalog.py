"""pads_models.ground.catalog: the shipped catalogues, star positions against ERFA's own routines,
the Table 3-5 transcription against Hipparcos, and the instrument magnitude."""

import math
import subprocess
import sys
from pathlib import Path

import erfa
import numpy as np
import pytest

from pads_models.ground import astro, catalog
from pads_models.ground.rotations import angle_between, unit_vector

ROOT = Path(__file__).resolve().parents[1]
ARCSEC = math.pi / 180 / 3600
OUTLIERS = {"alpha UMi (Polaris)", "beta UMi (Kochab)", "gamma UMi (Pherkad)"}
# Johnson V of the Table 3-5 stars (Yale Bright Star Catalogue; report-reading.md Sec. 6.3)
V_REFERENCE = [
    0.08,
    1.25,
    1.90,
    1.79,
    2.47,
    1.79,
    1.98,
    2.27,
    2.44,
    2.08,
    2.68,
    3.01,
    2.87,
    2.23,
    3.23,
    2.24,
    3.17,
    3.05,
    3.37,
    3.14,
    2.73,
    3.66,
    2.79,
    2.93,
]


@pytest.fixture(scope="module")
def bright():
    return catalog.builtin("bright")


@pytest.fixture(scope="module")
def table():
    return catalog.builtin("table-3-5")


@pytest.fixture(scope="module")
def table_hip(bright, table):
    """The Hipparcos entries of the Table 3-5 stars, in table order."""
    return bright.subset(np.array([bright.index_of(f"HIP{h}") for h in table.hip]))


# --------------------------------------------------------------------------- the files


def test_bright_catalog_contents(bright):
    assert len(bright) == 8916
    assert np.nanmax(bright.v_mag) <= 6.5
    assert bright.frame == "icrs" and astro.julian_year(bright.epoch_jd) == pytest.approx(1991.25)
    assert np.isfinite(bright.parallax_rad).all() and np.isfinite(bright.bv).all()
    assert (bright.v_mag < 3.5).sum() == pytest.approx(285, abs=5)  # about 290 to V = 3.5


def test_bright_catalog_regenerates(tmp_path):
    out = tmp_path / "bright.csv"
    subprocess.run(
        [sys.executable, str(ROOT / "catalogs" / "build_bright_stars.py"), "--out", str(out)],
        check=True,
        capture_output=True,
    )
    assert out.read_bytes() == (ROOT / "catalogs" / "bright_stars.csv").read_bytes()


def test_table_3_5_as_printed(table):
    assert len(table) == 24
    assert table.ids[0] == "HR1708" and table.mag_inst[0] == 0.658  # Capella
    assert table.ids[-1] == "HR915" and table.mag_inst[-1] == 3.439  # gamma Per
    assert np.all(np.diff(table.mag_inst) >= 0)  # sorted by mag
    assert table.frame == "mean" and table.equinox == "B1966.0"
    assert math.degrees(table.dec_rad.min()) == pytest.approx(44.9443)  # Menkalinan


def test_table_3_5_cross_identifications(bright, table):
    """Each HIP number is the Hipparcos star nearest the printed position (within 2.5 arcmin,
    the next one more than 10 arcmin away)."""
    ra, dec = catalog.mean_place(bright, astro.besselian_epoch_jd(1966.0))
    sky = unit_vector(ra, dec)
    for i in range(len(table)):
        sep = angle_between(sky, unit_vector(table.ra_rad[i], table.dec_rad[i])) / ARCSEC
        nearest, second = np.argsort(sep)[:2]
        assert bright.hip[nearest] == table.hip[i]
        assert sep[nearest] < 150 and sep[second] > 600


# --------------------------------------------------------------------------- photometry


def test_v_from_hp_against_published_v(table_hip):
    """Bessell's V - Hp reproduces the catalogued V of the Table 3-5 stars to 0.04 mag
    (gamma Cas, an irregular variable, excepted)."""
    diff = table_hip.v_mag - np.array(V_REFERENCE)
    assert np.abs(np.delete(diff, 4)).max() < 0.04
    assert abs(diff[4]) > 0.2


def test_bessell_table():
    assert catalog.v_from_hp(1.0, 0.0) == pytest.approx(1.0 - 0.0126, abs=0.001)  # A0
    assert catalog.v_from_hp(1.0, 1.0) - 1.0 == pytest.approx(-0.157, abs=0.005)  # K giant
    assert np.all(np.diff(catalog.BESSELL_BV) > 0)


def test_instrument_magnitude_fits_table_3_5(table, table_hip):
    """The printed magnitudes are V + k (B-V): least squares gives k = 0.58 with 0.12 mag
    rms; the default k = 0.57 leaves the same rms and a mean offset below 0.02 mag."""
    y = table.mag_inst - table_hip.v_mag
    k = np.sum(table_hip.bv * y) / np.sum(table_hip.bv**2)
    assert k == pytest.approx(catalog.INSTRUMENT_COLOR_COEFFICIENT, abs=0.02)
    model = catalog.instrument_magnitude(table_hip.v_mag, table_hip.bv)
    assert np.sqrt(np.mean((table.mag_inst - model) ** 2)) < 0.13
    assert abs(np.mean(table.mag_inst - model)) < 0.02
    # selecting on the model keeps every Table 3-5 star at the +3.5 limit but zeta Cas
    # (V 3.67, printed 3.388 but modelled 3.56)
    assert table.ids[model > 3.5].tolist() == ["HR153"]


def test_magnitude_systems(table, bright):
    assert table.magnitudes("instrument") == pytest.approx(table.mag_inst)
    assert np.isnan(table.magnitudes("V")).all()  # the table prints no V
    capella = bright.index_of("HIP24608")
    assert bright.magnitudes("V")[capella] == pytest.approx(0.09, abs=0.01)
    assert bright.magnitudes("instrument", 0.5, 0.1)[capella] == pytest.approx(
        bright.v_mag[capella] + 0.5 * bright.bv[capella] + 0.1
    )


# --------------------------------------------------------------------------- positions


@pytest.mark.parametrize("date", ["1966-06-01", "2000-01-01T12:00:00", "2026-03-20", "2090-12-31"])
def test_apparent_place_matches_erfa_atci13(bright, date):
    """apparent_place (space motion, parallax, light deflection, aberration, nutation) for
    the 94 stars brighter than V = 2.5 agrees with ERFA's own ICRS -> CIRS transformation
    (eraAtci13, converted to the equinox with the equation of the origins) to 1 mas."""
    stars = bright.subset(bright.v_mag < 2.5)
    jd = astro.parse_utc(date).jd_tt
    ra, dec = catalog.apparent_place(stars, jd)
    pm_ra = stars.pm_ra_cosdec_rad_per_yr / np.cos(stars.dec_rad)
    r, d, pr, pd, px, rv = erfa.pmsafe(
        stars.ra_rad,
        stars.dec_rad,
        pm_ra,
        stars.pm_dec_rad_per_yr,
        stars.parallax_rad / ARCSEC,
        0.0,
        stars.epoch_jd,
        0.0,
        erfa.DJ00,
        0.0,
    )
    ri, di, eo = erfa.atci13(r, d, pr, pd, px, rv, jd, 0.0)
    sep = erfa.seps(ra, dec, erfa.anp(ri - eo), di) / ARCSEC
    assert sep.max() < 1e-3


@pytest.mark.parametrize(
    "date, centuries", [("1966-01-01", 0.34), ("2026-03-20", 0.26), ("2100-01-01", 1.0)]
)
def test_mean_place_matches_the_fk5_route(bright, date, centuries):
    """mean_place (IAU 2006 precession) against ERFA's Hipparcos -> FK5 conversion followed by
    IAU 1976 precession: they differ by the known correction of the 1976 precession rate,
    0.3 arcsec per century, plus the FK5 frame's 20 mas."""
    stars = bright.subset(bright.v_mag < 2.5)
    jd = astro.parse_utc(date).jd_tt
    ra, dec = catalog.mean_place(stars, jd)
    pm_ra = stars.pm_ra_cosdec_rad_per_yr / np.cos(stars.dec_rad)
    r, d, pr, pd, px, rv = erfa.pmsafe(
        stars.ra_rad,
        stars.dec_rad,
        pm_ra,
        stars.pm_dec_rad_per_yr,
        stars.parallax_rad / ARCSEC,
        0.0,
        stars.epoch_jd,
        0.0,
        erfa.DJ00,
        0.0,
    )
    fk5 = erfa.h2fk5(r, d, pr, pd, px, rv)
    r5, d5, *_ = erfa.pmsafe(*fk5, erfa.DJ00, 0.0, jd, 0.0)
    u = unit_vector(r5, d5) @ erfa.pmat76(jd, 0.0).T
    sep = angle_between(unit_vector(ra, dec), u) / ARCSEC
    assert sep.max() < 0.35 * centuries + 0.03


def test_table_3_5_positions_fit_1966(table, table_hip):
    """Table 3-5 against Hipparcos carried to the mean equator and equinox of B1966.0:
    17 arcsec rms per axis without Polaris, Kochab and Pherkad, which are off by 60 to
    130 arcsec (the printed table's errors); the best-fitting epoch is 1966.0 +/- 0.3, and
    1974 (the report's time) is off by minutes of arc."""

    def residuals(year):
        ra, dec = catalog.mean_place(table_hip, astro.besselian_epoch_jd(year))
        d_ra = np.angle(np.exp(1j * (table.ra_rad - ra))) * np.cos(dec) / ARCSEC
        return d_ra, (table.dec_rad - dec) / ARCSEC

    d_ra, d_dec = residuals(1966.0)
    total = np.hypot(d_ra, d_dec)
    assert set(table.names[total > 55]) == OUTLIERS
    assert total.max() == pytest.approx(132.5, abs=1)  # Polaris
    good = total < 55
    rms = np.sqrt(np.mean(np.r_[d_ra[good], d_dec[good]] ** 2))
    assert 14 < rms < 20
    years = np.arange(1963.0, 1969.01, 0.1)
    fits = [np.sqrt(np.mean(np.r_[a[good], d[good]] ** 2)) for a, d in map(residuals, years)]
    assert years[np.argmin(fits)] == pytest.approx(1966.0, abs=0.3)
    d_ra74, d_dec74 = residuals(1974.0)
    assert np.sqrt(np.mean(np.r_[d_ra74[good], d_dec74[good]] ** 2)) > 100


def test_directions_of_a_mean_frame_catalog(table):
    """A mean-of-B1966 catalogue without proper motions is its printed position rotated into
    GCRS by the precession matrix of its equinox, at any date."""
    u = catalog.directions_eci(table, astro.parse_utc("2026-01-01").jd_tt)
    printed = unit_vector(table.ra_rad, table.dec_rad)
    rot = astro.precession_matrix(astro.besselian_epoch_jd(1966.0))
    assert u @ rot.T == pytest.approx(printed, abs=1e-12)


# --------------------------------------------------------------------------- the file format


def test_csv_round_trip(bright, table_hip, tmp_path):
    text = catalog.catalog_csv_text(table_hip, "Table 3-5 stars from Hipparcos", "a note")
    path = tmp_path / "sub.csv"
    path.write_text(text)
    back = catalog.load_catalog(path)
    assert back.ids.tolist() == table_hip.ids.tolist()
    assert back.ra_rad == pytest.approx(table_hip.ra_rad, abs=1e-9 * math.pi / 180)
    assert back.pm_dec_rad_per_yr == pytest.approx(table_hip.pm_dec_rad_per_yr, rel=1e-3)
    assert back.v_mag == pytest.approx(table_hip.v_mag)
    assert back.epoch_jd == pytest.approx(bright.epoch_jd, abs=1e-6)
    assert back.title == "Table 3-5 stars from Hipparcos"


GOOD = "# pads-catalog/1\nid,ra_deg,dec_deg,mag_inst\nA,10,20,1.5\nB,30,-40,2.5\n"


def test_minimal_catalog_and_defaults(tmp_path):
    path = tmp_path / "mini.csv"
    path.write_text(GOOD)
    cat = catalog.load_catalog(path)
    assert cat.ids.tolist() == ["A", "B"] and cat.frame == "icrs"
    assert cat.epoch_jd == erfa.DJ00 and np.isnan(cat.v_mag).all()
    assert (cat.hip == 0).all()


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("", "no column header and no stars"),
        ("id,ra_deg,dec_deg,mag_inst\n", "no stars"),
        ("id,ra_deg,mag_inst\nA,10,1\n", "missing column 'dec_deg'"),
        ("id,ra_deg,dec_deg\nA,10,20\n", "no magnitude"),
        ("id,ra,dec_deg,mag_inst\nA,10,20,1\n", "unknown column 'ra'"),
        (
            GOOD.replace("B,30,", "B,3x0,"),
            "mini.csv:4: ra_deg: expected a finite number, got '3x0'",
        ),
        (GOOD.replace("1.5", "nan"), "mini.csv:3: mag_inst: expected a finite number"),
        (GOOD.replace("B,30,-40,2.5", "B,30,-40"), "mini.csv:4: expected 4 fields, got 3"),
        (GOOD.replace("B,30,-40", "B,30,-95"), "expected 0 <= ra_deg < 360 and |dec_deg| <= 90"),
        (GOOD.replace("B,30,-40", "B,360,-40"), "expected 0 <= ra_deg < 360"),
        (GOOD.replace("B,30", "A,30"), "duplicate star id 'A'"),
        (GOOD.replace("B,30,-40", "B,,-40"), "ra_deg: empty for star 2"),
        ("# frame: galactic\n" + GOOD, "frame: expected 'icrs' or 'mean'"),
        ("# frame: mean\n" + GOOD, "equinox: expected an epoch such as J2000.0"),
        ("# epoch: 1991.25\n" + GOOD, "epoch: expected an epoch"),
        ("id,hip,ra_deg,dec_deg,mag_inst\nA,12.5,10,20,1\n", "hip: expected a whole number"),
        ("id,hip,ra_deg,dec_deg,mag_inst\nA,-3,10,20,1\n", "mini.csv:2: hip: expected a whole"),
        ("id,hip,ra_deg,dec_deg,mag_inst\nA,1e30,10,20,1\n", "hip: expected a whole number"),
        (f"id,hip,ra_deg,dec_deg,mag_inst\nA,{2**63},10,20,1\n", "hip: expected a whole number"),
        ("id,ra_deg,dec_deg,mag_inst\nA,1e999,20,1\n", "ra_deg: expected a finite number"),
        ("a\x00b", "binary content"),
    ],
)
def test_malformed_catalogs(tmp_path, text, fragment):
    path = tmp_path / "mini.csv"
    path.write_text(text)
    with pytest.raises(catalog.CatalogError) as info:
        catalog.load_catalog(path)
    assert str(info.value).startswith(str(path))
    assert fragment in str(info.value)


def test_unreadable_catalogs(tmp_path):
    with pytest.raises(catalog.CatalogError, match="no such catalog file"):
        catalog.load_catalog(tmp_path / "nope.csv")
    with pytest.raises(catalog.CatalogError, match="is a directory"):
        catalog.load_catalog(tmp_path)
    (tmp_path / "latin1.csv").write_bytes(b"id,ra_deg,dec_deg,mag_inst\n\xe9,1,2,3\n")
    with pytest.raises(catalog.CatalogError, match="not UTF-8"):
        catalog.load_catalog(tmp_path / "latin1.csv")
