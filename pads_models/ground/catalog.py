"""Star catalogues: the report's Table 3-5 and a Hipparcos-derived bright-star catalogue, star
positions at any date, and the tracker's instrument magnitude (report Sec. 3.2, Table 3-5;
Sec. 4.1.1 photometry; Sec. 5.2.2 star coordinates and aberration).

Catalogue files are CSV with ``# key: value`` header lines (format ``pads-catalog/1``)::

    # pads-catalog/1
    # frame: icrs              (or: mean, with "# equinox: B1966.0": mean equator and equinox)
    # epoch: J1991.25          (epoch of the positions; default J2000.0, or the equinox)
    hip,ra_deg,dec_deg,pm_ra_cosdec_mas_per_yr,pm_dec_mas_per_yr,parallax_mas,...

``ra_deg`` and ``dec_deg`` are required, with ``mag_inst`` (the tracker's instrument
magnitude) or ``v_mag`` (selecting on instrument magnitudes then needs ``bv`` too); every
other column is optional (an empty cell is unknown).  docs/availability.md documents every
column.  A star's id is its ``id`` column, else ``HIP<hip>``.

Positions: ``directions_eci`` gives GCRS unit vectors at a date (space motion with
``erfa.pmpx``; annual parallax if an observer position is given), ``mean_place`` the mean
equator and equinox of date (IAU 2006 precession) and ``apparent_place`` the true equator
and equinox of date with light deflection by the Sun and annual aberration (the route of
``erfa.atci13``, equinox-based).

Instrument magnitude.  The tracker's +3.5 limit is an A0-star magnitude in the band of its
red-extended S-20 photocathode (Sec. 4.1.1), whose effective wavelength lies between the
Johnson B and V bands, so red stars come out fainter than their V: Table 3-5 prints
V + 0.57 (B - V) to about 0.1 mag (``instrument_magnitude``; report-reading.md Sec. 6.3).
"""

from __future__ import annotations

import csv
import functools
import hashlib
import io
import json
import math
import os
import zipfile
from dataclasses import dataclass, replace
from pathlib import Path

import erfa
import numpy as np

from pads_models import cache as user_cache
from pads_models.data import data_folder
from pads_models.ground import astro
from pads_models.ground.rotations import ra_dec
from pads_models.units import RAD_PER_ARCSEC, RAD_PER_DEG

CATALOG_DIR = data_folder("catalogs")
BUILTIN = {
    "bright": CATALOG_DIR / "bright_stars.csv",
    "table-3-5": CATALOG_DIR / "table_3_5_geo.csv",
}
FORMAT = "pads-catalog/1"

INSTRUMENT_COLOR_COEFFICIENT = 0.57  # d(m_inst)/d(B-V), fitted to Table 3-5 (0.1 mag rms)

# Bessell (2000, PASP 112, 961), Table 2: for B-G main-sequence stars and K-M giants, the
# Tycho colour BT-VT, the Johnson colour offset (B-V) - (BT-VT) and V - Hp, in mmag.
_BESSELL_BT_VT = np.round(np.arange(-0.25, 2.0001, 0.05), 3)
_BESSELL_DBV_MMAG = np.array(
    [
        31,
        21,
        11,
        5,
        2,
        -5,
        -10,
        -17,
        -20,
        -21,
        -23,
        -25,
        -25,
        -26,
        -30,
        -35,
        -45,
        -51,
        -60,
        -68,
        -76,
        -85,
        -94,
        -104,
        -113,
        -122,
        -131,
        -142,
        -154,
        -166,
        -178,
        -189,
        -199,
        -210,
        -222,
        -234,
        -245,
        -256,
        -266,
        -277,
        -288,
        -299,
        -309,
        -320,
        -331,
        -342,
    ]
)
_BESSELL_V_HP_MMAG = np.array(
    [
        66,
        51,
        36,
        21,
        6,
        -11,
        -25,
        -38,
        -48,
        -58,
        -69,
        -79,
        -87,
        -94,
        -101,
        -108,
        -114,
        -120,
        -127,
        -131,
        -134,
        -137,
        -142,
        -147,
        -151,
        -155,
        -158,
        -157,
        -160,
        -162,
        -164,
        -166,
        -166,
        -165,
        -164,
        -161,
        -157,
        -153,
        -148,
        -143,
        -137,
        -131,
        -125,
        -119,
        -112,
        -106,
    ]
)
BESSELL_BV = _BESSELL_BT_VT + _BESSELL_DBV_MMAG / 1000.0  # Johnson B-V of each row
BESSELL_V_MINUS_HP = _BESSELL_V_HP_MMAG / 1000.0


def v_from_hp(hp_mag: np.ndarray, bv: np.ndarray) -> np.ndarray:
    """Johnson V estimated from the Hipparcos magnitude Hp and the Johnson B-V: V - Hp from
    Bessell (2000) Table 2, interpolated linearly in B-V (-0.22 to 1.66; held at the end
    values outside it).  About 0.01 mag for normal stars; M stars and strongly reddened
    stars can be off by several hundredths."""
    return np.asarray(hp_mag, dtype=float) + np.interp(bv, BESSELL_BV, BESSELL_V_MINUS_HP)


def instrument_magnitude(
    v_mag: np.ndarray,
    bv: np.ndarray,
    color_coefficient: float = INSTRUMENT_COLOR_COEFFICIENT,
    offset_mag: float = 0.0,
) -> np.ndarray:
    """The tracker's S-20 instrument magnitude, A0-referenced: V + k (B-V) + offset."""
    return (
        np.asarray(v_mag, dtype=float)
        + color_coefficient * np.asarray(bv, dtype=float)
        + offset_mag
    )


class CatalogError(ValueError):
    """A catalogue file that cannot be read; the message starts with ``file[:line]:``."""


# --------------------------------------------------------------------------- the catalogue


@dataclass(frozen=True)
class StarCatalog:
    """Stars as arrays of length n.  Positions are in the catalogue's own frame at
    ``epoch_jd`` (TT); ``gcrs_from_catalog`` rotates that frame into GCRS (identity for
    ICRS, the transposed IAU 2006 precession matrix of the equinox for a mean frame).
    Unknown numbers are NaN, unknown HIP/HR numbers 0."""

    title: str
    source: str
    ids: np.ndarray
    names: np.ndarray
    hip: np.ndarray
    hr: np.ndarray
    ra_rad: np.ndarray
    dec_rad: np.ndarray
    pm_ra_cosdec_rad_per_yr: np.ndarray
    pm_dec_rad_per_yr: np.ndarray
    parallax_rad: np.ndarray
    mag_inst: np.ndarray
    v_mag: np.ndarray
    bv: np.ndarray
    hp_mag: np.ndarray
    frame: str
    equinox: str
    epoch_jd: float
    gcrs_from_catalog: np.ndarray

    def __len__(self) -> int:
        return len(self.ids)

    def subset(self, index: np.ndarray) -> StarCatalog:
        """The stars selected by a boolean mask or an index array, in that order."""
        arrays = {name: getattr(self, name)[index] for name in _ARRAY_FIELDS}
        return replace(self, **arrays)

    def magnitudes(
        self,
        system: str,
        color_coefficient: float = INSTRUMENT_COLOR_COEFFICIENT,
        offset_mag: float = 0.0,
    ) -> np.ndarray:
        """Magnitude of each star in ``system``: "instrument" (the printed ``mag_inst`` where
        the catalogue has one, else V + k (B-V) + offset) or "V".  NaN where unknown."""
        if system == "V":
            return self.v_mag.copy()
        if system != "instrument":
            raise ValueError(f"unknown magnitude system {system!r} (instrument or V)")
        modelled = instrument_magnitude(self.v_mag, self.bv, color_coefficient, offset_mag)
        return np.where(np.isnan(self.mag_inst), modelled, self.mag_inst)

    def index_of(self, star_id: str) -> int:
        return int(np.flatnonzero(self.ids == star_id)[0])


_ARRAY_FIELDS = (
    "ids",
    "names",
    "hip",
    "hr",
    "ra_rad",
    "dec_rad",
    "pm_ra_cosdec_rad_per_yr",
    "pm_dec_rad_per_yr",
    "parallax_rad",
    "mag_inst",
    "v_mag",
    "bv",
    "hp_mag",
)

# column -> (kind, StarCatalog field, scale to SI); kind: "text", "count" or "number"
_COLUMNS = {
    "id": ("text", "ids", None),
    "name": ("text", "names", None),
    "hip": ("count", "hip", None),
    "hr": ("count", "hr", None),
    "ra_deg": ("number", "ra_rad", RAD_PER_DEG),
    "dec_deg": ("number", "dec_rad", RAD_PER_DEG),
    "pm_ra_cosdec_mas_per_yr": ("number", "pm_ra_cosdec_rad_per_yr", RAD_PER_ARCSEC / 1000),
    "pm_dec_mas_per_yr": ("number", "pm_dec_rad_per_yr", RAD_PER_ARCSEC / 1000),
    "parallax_mas": ("number", "parallax_rad", RAD_PER_ARCSEC / 1000),
    "mag_inst": ("number", "mag_inst", 1.0),
    "v_mag": ("number", "v_mag", 1.0),
    "bv": ("number", "bv", 1.0),
    "hp_mag": ("number", "hp_mag", 1.0),
}
_HEADER_KEYS = ("title", "frame", "equinox", "epoch", "source")
MAX_CATALOG_BYTES = 64 << 20  # some 500 000 stars


def load_catalog(path: str | Path) -> StarCatalog:
    """Read a ``pads-catalog/1`` CSV file.  Raises CatalogError (``file[:line]: what``)
    for a missing, unreadable or malformed file."""
    import stat

    file = str(path)
    try:
        info = os.stat(path)
        if not stat.S_ISREG(info.st_mode) and not stat.S_ISDIR(info.st_mode):
            raise CatalogError(f"{file}: not a regular file, expected a catalog file")
        if info.st_size > MAX_CATALOG_BYTES:
            raise CatalogError(
                f"{file}: {info.st_size >> 20} MiB, more than a catalog file of "
                f"{MAX_CATALOG_BYTES >> 20} MiB can be"
            )
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CatalogError(f"{file}: no such catalog file") from None
    except IsADirectoryError:
        raise CatalogError(f"{file}: is a directory, expected a catalog file") from None
    except UnicodeDecodeError:
        raise CatalogError(f"{file}: not UTF-8 text, expected a CSV catalog file") from None
    except OSError as exc:
        raise CatalogError(f"{file}: cannot read: {exc.strerror or exc}") from None
    return parse_catalog(text, file)


def parse_catalog(text: str, file: str = "<catalog>") -> StarCatalog:
    """A catalogue from the text of a ``pads-catalog/1`` file (see ``load_catalog``); its
    header and columns read back from the user's cache when this text was read before
    (``_cached``), else parsed (``_parse``) and stored there."""
    if "\x00" in text:
        raise CatalogError(f"{file}: binary content, expected a CSV catalog file")
    key = hashlib.sha256(_code_digest() + text.encode("utf-8", "surrogatepass")).hexdigest()
    found = _cached(key)
    header, values = found if found is not None else _parse(text, file)
    n = len(values["ra_deg"])
    fields = _fields(values, n, file)
    frame = header.get("frame", "icrs")
    if frame == "icrs":
        equinox, rotation = "J2000.0", np.eye(3)
    elif frame == "mean":
        equinox = header.get("equinox", "")
        rotation = astro.precession_matrix(_epoch(equinox, "equinox", file)).T
    else:
        raise CatalogError(f"{file}: frame: expected 'icrs' or 'mean', got {frame!r}")
    epoch_text = header.get("epoch", equinox)
    catalog = StarCatalog(
        title=header.get("title", Path(file).stem),
        source=file,
        frame=frame,
        equinox=equinox,
        epoch_jd=_epoch(epoch_text, "epoch", file),
        gcrs_from_catalog=rotation,
        **fields,
    )
    if found is None:
        _store(key, header, values)
    return catalog


def _parse(text: str, file: str) -> tuple[dict[str, str], dict[str, np.ndarray]]:
    """The header keys and the columns (name -> array) of a catalogue's text, checked."""
    header: dict[str, str] = {}
    body: list[tuple[int, str]] = []
    for n, line in enumerate(text.splitlines(), 1):
        if line.startswith("#"):
            key, sep, value = line[1:].partition(":")
            if sep and key.strip() in _HEADER_KEYS:
                header[key.strip()] = value.strip()
        elif line.strip():
            body.append((n, line))
    if not body:
        raise CatalogError(f"{file}: no column header and no stars (expected a CSV catalog)")
    rows = list(csv.reader(line for _, line in body))
    columns = [c.strip() for c in rows[0]]
    unknown = [c for c in columns if c not in _COLUMNS]
    if unknown:
        raise CatalogError(
            f"{file}:{body[0][0]}: unknown column '{unknown[0]}' (known: {', '.join(_COLUMNS)})"
        )
    for required in ("ra_deg", "dec_deg"):
        if required not in columns:
            raise CatalogError(f"{file}:{body[0][0]}: missing column '{required}'")
    if not {"mag_inst", "v_mag"} & set(columns):
        raise CatalogError(
            f"{file}:{body[0][0]}: no magnitude: expected a 'mag_inst' or a "
            "'v_mag' column (the instrument magnitude also needs 'bv' with "
            "'v_mag')"
        )
    n = len(rows) - 1
    if n == 0:
        raise CatalogError(f"{file}: no stars")
    for (line_no, _), row in zip(body[1:], rows[1:], strict=True):
        if len(row) != len(columns):
            raise CatalogError(f"{file}:{line_no}: expected {len(columns)} fields, got {len(row)}")
    line_numbers = [line_no for line_no, _ in body[1:]]
    cells = zip(*rows[1:], strict=True)  # column by column
    values = {
        c: _column([cell.strip() for cell in column], c, line_numbers, file)
        for c, column in zip(columns, cells, strict=True)
    }
    return header, values


# --------------------------------------------------------------------------- the user's cache
# A catalogue's header and columns as ``_parse`` made them, in an uncompressed .npz (no
# pickles: text columns are stored as unicode arrays), keyed by the sha256 of the file's text
# and of this module's code: the bright-star catalogue parses in 60 ms and reads back in a few
# (benchmarks/RESULTS-startup.md).  What is read back is checked as the parser checks a file
# (names, types, lengths, counts >= 0, no infinity) and goes through the same ``_fields``; an
# entry that does not pass is not used, and is written again.

CACHE_MAX_BYTES = 4 * MAX_CATALOG_BYTES  # an entry larger is not kept (text: 4 bytes a char)


@functools.cache
def _code_digest() -> bytes:
    """The digest of this module's code: a change of the parser is a new key."""
    return hashlib.sha256(Path(__file__).read_bytes()).digest()


def _cache_path(key: str) -> Path | None:
    folder = user_cache.folder("catalog")
    return None if folder is None else folder / f"{key}.npz"


def _cached(key: str) -> tuple[dict[str, str], dict[str, np.ndarray]] | None:
    """The header and columns stored under ``key`` (the digest of the code and the text), or
    None when absent, refused, or not what ``_parse`` makes."""
    path = _cache_path(key)
    data = None if path is None else user_cache.read_entry(path, CACHE_MAX_BYTES)
    if data is None:
        return None
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as archive:  # stored, as np.savez writes: a
            members = archive.infolist()  # compressed member could inflate without bound
        if any(m.compress_type != zipfile.ZIP_STORED for m in members):
            return None
        with np.load(io.BytesIO(data), allow_pickle=False) as entry:
            arrays = {name: entry[name] for name in entry.files}
        header = json.loads(str(arrays.pop("header")[()]))
    except Exception:  # whatever is wrong with an entry (numpy raises many kinds): not used
        return None
    if not isinstance(header, dict) or not all(
        k in _HEADER_KEYS and isinstance(v, str) for k, v in header.items()
    ):
        return None
    if not set(arrays) <= set(_COLUMNS) or {"ra_deg", "dec_deg"} - set(arrays):
        return None
    if not {"mag_inst", "v_mag"} & set(arrays):
        return None
    lengths = {a.shape for a in arrays.values()}
    if len(lengths) != 1 or len(next(iter(lengths))) != 1 or not next(iter(lengths))[0]:
        return None
    values = {}
    for name, a in arrays.items():
        kind = _COLUMNS[name][0]
        if kind == "text" and a.dtype.kind == "U":
            values[name] = a.astype(object)
        elif kind == "count" and a.dtype == np.int64 and (a >= 0).all():
            values[name] = a
        elif kind == "number" and a.dtype == np.float64 and not np.isinf(a).any():
            values[name] = a
        else:
            return None
    return header, values


def _store(key: str, header: dict[str, str], values: dict[str, np.ndarray]) -> None:
    """Keep a parsed catalogue's header and columns (nothing when the cache is off)."""
    path = _cache_path(key)
    # a unicode column is as wide as its longest cell: one long name among many stars would
    # make it far larger than the file
    width = {c: max(map(len, v), default=0) for c, v in values.items() if v.dtype == object}
    size = sum(4 * width[c] * len(v) if c in width else v.nbytes for c, v in values.items())
    if path is None or size > CACHE_MAX_BYTES:
        return
    out = io.BytesIO()
    arrays = {c: v.astype(str) if v.dtype == object else v for c, v in values.items()}
    np.savez(out, header=np.array(json.dumps(header)), **arrays)
    user_cache.write_entry(path, out.getvalue())


def _epoch(text: str, key: str, file: str) -> float:
    try:
        return astro.epoch_jd(text)
    except ValueError as exc:
        raise CatalogError(f"{file}: {key}: {exc}") from None


def _column(cells: list[str], column: str, line_numbers: list[int], file: str) -> np.ndarray:
    """One column as an array: text as objects, numbers as float (NaN where empty) and
    counts as int (0 where empty); the first bad cell is reported with its line."""
    kind = _COLUMNS[column][0]
    if kind == "text":
        return np.array(cells, dtype=object)
    try:  # Python's own parsers, cell by cell: under half the time of numpy's from text
        if kind == "count":
            counts = np.array([int(c) if c else 0 for c in cells], dtype=np.int64)
            if (counts >= 0).all():
                return counts
        else:
            values = np.array([float(c) if c else math.nan for c in cells])
            if np.isfinite(values).sum() == len(cells) - cells.count(""):
                return values
    except (ValueError, OverflowError):
        pass
    what = "a whole number" if kind == "count" else "a finite number"
    for cell, line_no in zip(cells, line_numbers, strict=True):
        try:
            ok = cell == "" or (
                0 <= int(cell) < 2**63 if kind == "count" else math.isfinite(float(cell))
            )
        except ValueError:
            ok = False
        if not ok:
            raise CatalogError(f"{file}:{line_no}: {column}: expected {what}, got {cell!r}")
    raise AssertionError("unreachable: a column failed to convert but every cell is valid")


def _fields(values: dict[str, np.ndarray], n: int, file: str) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    for column, (kind, name, scale) in _COLUMNS.items():
        data = values.get(column)
        if data is None:
            data = np.full(
                n,
                "" if kind == "text" else 0 if kind == "count" else np.nan,
                dtype=object if kind == "text" else np.int64 if kind == "count" else float,
            )
        out[name] = data * scale if kind == "number" else data
    for column in ("ra_deg", "dec_deg"):
        missing = np.flatnonzero(np.isnan(values[column]))
        if missing.size:
            raise CatalogError(f"{file}: {column}: empty for star {missing[0] + 1}")
    ra_deg, dec_deg = values["ra_deg"], values["dec_deg"]
    bad = np.flatnonzero((ra_deg < 0) | (ra_deg >= 360) | (np.abs(dec_deg) > 90))
    if bad.size:
        i = bad[0]
        raise CatalogError(
            f"{file}: star {i + 1}: expected 0 <= ra_deg < 360 and "
            f"|dec_deg| <= 90, got ({ra_deg[i]:g}, {dec_deg[i]:g})"
        )
    if "id" not in values:
        out["ids"] = np.array(
            [f"HIP{h}" if h else f"star{i + 1}" for i, h in enumerate(out["hip"])], dtype=object
        )
    unique, counts = np.unique(out["ids"].astype(str), return_counts=True)
    if (counts > 1).any():
        raise CatalogError(f"{file}: duplicate star id '{unique[counts > 1][0]}'")
    return out


def builtin(name: str) -> StarCatalog:
    """A catalogue shipped in ``catalogs/``: "bright" or "table-3-5"."""
    return load_catalog(BUILTIN[name])


def catalog_csv_text(cat: StarCatalog, title: str, note: str = "") -> str:
    """A ``pads-catalog/1`` CSV text of a catalogue (what ``load_catalog`` reads back)."""
    out = io.StringIO()
    out.write(f"# {FORMAT}\n# title: {title}\n")
    if note:
        out.writelines(f"# {line}\n" for line in note.splitlines())
    out.write(f"# frame: {cat.frame}\n")
    if cat.frame == "mean":
        out.write(f"# equinox: {cat.equinox}\n")
    out.write(f"# epoch: J{astro.julian_year(cat.epoch_jd):.9g}\n")
    mas = RAD_PER_ARCSEC / 1000
    columns = [
        ("id", cat.ids, None),
        ("name", cat.names, None),
        ("hip", cat.hip, None),
        ("hr", cat.hr, None),
        ("ra_deg", cat.ra_rad / RAD_PER_DEG, 8),
        ("dec_deg", cat.dec_rad / RAD_PER_DEG, 8),
        ("pm_ra_cosdec_mas_per_yr", cat.pm_ra_cosdec_rad_per_yr / mas, 2),
        ("pm_dec_mas_per_yr", cat.pm_dec_rad_per_yr / mas, 2),
        ("parallax_mas", cat.parallax_rad / mas, 2),
        ("mag_inst", cat.mag_inst, 3),
        ("v_mag", cat.v_mag, 3),
        ("bv", cat.bv, 3),
        ("hp_mag", cat.hp_mag, 4),
    ]
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow([c[0] for c in columns])
    for i in range(len(cat)):
        writer.writerow([_format(values[i], digits) for _, values, digits in columns])
    return out.getvalue()


def _format(value, digits):
    if digits is None:
        return "" if value in (0, "") else str(value)
    return "" if np.isnan(value) else f"{value:.{digits}f}"


# --------------------------------------------------------------------------- positions


def _space_motion_unit_vectors(
    cat: StarCatalog, jd_tt: float, observer_bary_au: np.ndarray | None
) -> np.ndarray:
    """Coordinate directions at ``jd_tt`` in the catalogue frame (erfa.pmpx: proper motion,
    parallax from ``observer_bary_au`` given in that frame, or barycentric)."""
    pm_ra = np.nan_to_num(cat.pm_ra_cosdec_rad_per_yr) / np.cos(cat.dec_rad)
    pm_dec = np.nan_to_num(cat.pm_dec_rad_per_yr)
    parallax_arcsec = np.nan_to_num(cat.parallax_rad) / RAD_PER_ARCSEC
    years = (jd_tt - cat.epoch_jd) / erfa.DJY
    pob = np.zeros(3) if observer_bary_au is None else np.asarray(observer_bary_au, float)
    return erfa.pmpx(cat.ra_rad, cat.dec_rad, pm_ra, pm_dec, parallax_arcsec, 0.0, years, pob)


def directions_eci(
    cat: StarCatalog, jd_tt: float, observer_bary_au: np.ndarray | None = None
) -> np.ndarray:
    """Unit vectors (n, 3) in GCRS axes of the stars at ``jd_tt``: catalogue position moved
    by its proper motion (and annual parallax when the observer's barycentric position,
    GCRS axes, au, is given).  No aberration: the "astrometric" place."""
    rot = cat.gcrs_from_catalog
    pob = None if observer_bary_au is None else rot.T @ np.asarray(observer_bary_au, float)
    return _space_motion_unit_vectors(cat, jd_tt, pob) @ rot.T


def mean_place(cat: StarCatalog, jd_tt: float) -> tuple[np.ndarray, np.ndarray]:
    """(RA, Dec) in radians, mean equator and equinox of ``jd_tt``: proper motion to the
    date, then IAU 2006 precession (barycentric, no aberration: a catalogue mean place)."""
    u = directions_eci(cat, jd_tt) @ astro.precession_matrix(jd_tt).T
    return ra_dec(u)


def apparent_place(cat: StarCatalog, jd_tt: float) -> tuple[np.ndarray, np.ndarray]:
    """(RA, Dec) in radians, true equator and equinox of ``jd_tt``, seen from the Earth's
    centre: proper motion, annual parallax, light deflection by the Sun (erfa.ldsun), annual
    aberration (erfa.ab, relativistic, with the Earth's barycentric velocity), then IAU
    2006/2000A precession-nutation."""
    pos_au, vel_au_per_day = astro.earth_pv_bary(jd_tt)
    u = directions_eci(cat, jd_tt, pos_au)
    sun_to_earth_au = -astro.sun_position_eci_m(jd_tt) / astro.AU_M
    sun_dist_au = float(np.linalg.norm(sun_to_earth_au))
    u = erfa.ldsun(u, sun_to_earth_au / sun_dist_au, sun_dist_au)
    beta = vel_au_per_day * (astro.AU_M / astro.DAY_S) / erfa.CMPS
    u = erfa.ab(u, beta, sun_dist_au, math.sqrt(1 - beta @ beta))
    return ra_dec(u @ astro.precession_nutation_matrix(jd_tt).T)


def counterparts(
    hip: np.ndarray,
    directions: np.ndarray,
    other_hip: np.ndarray,
    other_directions: np.ndarray,
    radius_rad: float,
) -> np.ndarray:
    """The entry of each star (n,) in another catalogue: the same HIP number where both know
    it, else the nearest star within ``radius_rad``; -1 where there is none.  Positions of
    one star in two catalogues can differ by minutes of arc (Table 3-5's B1966 places of
    Polaris and Kochab are 132 and 99 arcsec from Hipparcos'), so the number comes first."""
    out = np.full(len(hip), -1)
    if not len(other_hip):
        return out
    by_hip = {int(h): i for i, h in enumerate(other_hip) if h > 0}
    other = np.asarray(other_directions, float)
    for i, (h, u) in enumerate(zip(hip, np.asarray(directions, float), strict=True)):
        if h > 0 and int(h) in by_hip:
            out[i] = by_hip[int(h)]
            continue
        dots = other @ u
        j = int(np.argmax(dots))
        if dots[j] >= math.cos(radius_rad):
            out[i] = j
    return out
