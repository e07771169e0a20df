"""A catalogue's columns kept in the user's cache (``ground.catalog``, issue 22): read back
the same arrays as a parse, never a pickle, and an entry that is not what the parser makes
(damaged, edited out of range, of other types) is not used but parsed again and rewritten."""

from __future__ import annotations

import io
import json
import os
from pathlib import Path

import numpy as np
import pytest

from pads_models import cache
from pads_models.ground import catalog

from .conftest import tree_digest

BRIGHT = catalog.BUILTIN["bright"]  # numbers and counts
TABLE = catalog.BUILTIN["table-3-5"]  # with text columns (id, name)


def same(a: catalog.StarCatalog, b: catalog.StarCatalog) -> bool:
    for name, x in vars(a).items():
        y = getattr(b, name)
        if isinstance(x, np.ndarray):
            if x.dtype != y.dtype or x.shape != y.shape:
                return False
            if not np.array_equal(x, y, equal_nan=x.dtype.kind == "f"):
                return False
        elif x != y:
            return False
    return True


def parses(monkeypatch) -> list[str]:
    """The texts parsed from here on (not read from the cache)."""
    seen: list[str] = []
    parse = catalog._parse

    def counted(text, file):
        seen.append(file)
        return parse(text, file)

    monkeypatch.setattr(catalog, "_parse", counted)
    return seen


def entry(xdg: Path) -> Path:
    [found] = (xdg / "pads" / "catalog").glob("*.npz")
    return found


@pytest.mark.parametrize("path", [BRIGHT, TABLE])
def test_a_catalogue_read_again_comes_from_the_cache_with_the_same_arrays(xdg, monkeypatch, path):
    seen = parses(monkeypatch)
    first = catalog.load_catalog(path)
    assert seen == [str(path)]
    assert os.stat(entry(xdg)).st_mode & 0o777 == 0o600
    again = catalog.load_catalog(path)
    assert seen == [str(path)]  # not parsed again
    assert same(first, again)
    with cache.disabled():
        fresh = catalog.load_catalog(path)
    assert seen == [str(path)] * 2 and same(first, fresh)
    with np.load(entry(xdg), allow_pickle=False) as kept:  # loads without pickles
        assert all(kept[c].dtype.kind == "U" for c in ("id", "name") if c in kept.files)


def test_the_cache_off_writes_nothing(xdg, monkeypatch):
    monkeypatch.setenv(cache.OFF, "1")
    catalog.load_catalog(BRIGHT)
    assert not (xdg / "pads" / "catalog").exists()


def test_a_file_that_does_not_parse_is_not_kept(xdg, tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("id,ra_deg,dec_deg,mag_inst\nA,400,20,1\n")
    with pytest.raises(catalog.CatalogError, match="expected 0 <= ra_deg < 360"):
        catalog.load_catalog(path)
    assert not list((xdg / "pads" / "catalog").glob("*"))


def npz(**arrays) -> bytes:
    out = io.BytesIO()
    np.savez(out, **arrays)
    return out.getvalue()


def stored(xdg: Path) -> dict:
    with np.load(entry(xdg), allow_pickle=False) as found:
        return {k: found[k] for k in found.files}


def edits(good: dict) -> dict[str, bytes]:
    """Entries that are not what the parser makes, by name."""
    n = len(good["ra_deg"])
    ra_int = {**good, "ra_deg": good["ra_deg"].astype(np.int64)}
    inf = {**good, "dec_deg": np.where(np.arange(n) == 3, np.inf, good["dec_deg"])}
    negative = {**good, "hip": -good["hip"]}
    short = {**good, "mag_inst": good["mag_inst"][:-1]}
    scalar = {**good, "ra_deg": np.array(1.0)}
    two_d = {**good, "ra_deg": good["ra_deg"].reshape(1, -1)}
    out = {
        "garbage": b"not a zip file at all",
        "truncated": npz(**good)[:5000],
        "empty": b"",
        "a column not in the format": npz(**good, spin=good["ra_deg"]),
        "no ra_deg": npz(**{k: v for k, v in good.items() if k != "ra_deg"}),
        "no magnitude": npz(**{k: v for k, v in good.items() if k not in ("v_mag", "mag_inst")}),
        "no header": npz(**{k: v for k, v in good.items() if k != "header"}),
        "a header key not in the format": npz(**{**good, "header": np.array('{"owner": "x"}')}),
        "a header that is not a mapping": npz(**{**good, "header": np.array("[1, 2]")}),
        "a header value that is not text": npz(**{**good, "header": np.array('{"frame": 1}')}),
        "ra_deg as integers": npz(**ra_int),
        "an infinite dec_deg": npz(**inf),
        "negative hip": npz(**negative),
        "a short column": npz(**short),
        "a scalar column": npz(**scalar),
        "a 2-d column": npz(**two_d),
        "no stars": npz(**{k: (v if k == "header" else v[:0]) for k, v in good.items()}),
        "text as bytes": npz(**{**good, "name": good["name"].astype("S")}),
        "text as numbers": npz(**{**good, "id": good["ra_deg"]}),
    }
    compressed = io.BytesIO()
    np.savez_compressed(compressed, **good)
    out["compressed (it could inflate without bound)"] = compressed.getvalue()
    pickled = io.BytesIO()
    np.savez(pickled, **{**good, "name": good["name"].astype(object)}, allow_pickle=True)
    out["names as pickled objects"] = pickled.getvalue()
    return out


def test_a_planted_pickle_is_never_loaded(xdg, monkeypatch):
    """An object column in the entry would need a pickle to load: the entry is not used,
    and the pickle's code does not run."""
    catalog.load_catalog(TABLE)
    good = stored(xdg)

    class Boom:
        def __reduce__(self):
            return (os.system, ("touch " + str(xdg / "pwned"),))

    out = io.BytesIO()
    np.savez(out, **{**good, "name": np.array([Boom()] * len(good["ra_deg"]), dtype=object)})
    entry(xdg).write_bytes(out.getvalue())
    seen = parses(monkeypatch)
    assert same(catalog.load_catalog(TABLE), catalog.load_catalog(TABLE))
    assert seen == [str(TABLE)]  # parsed once, then read from the rewritten entry
    assert not (xdg / "pwned").exists()


def test_an_entry_not_what_the_parser_makes_is_parsed_again_and_rewritten(xdg, monkeypatch):
    right = catalog.load_catalog(TABLE)
    good = stored(xdg)
    for name, data in edits(good).items():
        entry(xdg).write_bytes(data)
        seen = parses(monkeypatch)
        got = catalog.load_catalog(TABLE)
        assert seen == [str(TABLE)], name  # not used
        assert same(got, right), name
        assert stored(xdg).keys() == good.keys(), name  # rewritten whole
        digest = tree_digest(xdg)
        assert same(catalog.load_catalog(TABLE), right) and seen == [str(TABLE)], name
        assert tree_digest(xdg) == digest, name  # the rewritten entry is read, not rewritten


def test_a_link_or_an_oversized_entry_is_never_read(xdg, tmp_path, monkeypatch):
    right = catalog.load_catalog(BRIGHT)
    path = entry(xdg)
    elsewhere = tmp_path / "elsewhere.npz"
    elsewhere.write_bytes(path.read_bytes())
    path.unlink()
    path.symlink_to(elsewhere)
    seen = parses(monkeypatch)
    assert same(catalog.load_catalog(BRIGHT), right) and len(seen) == 1
    monkeypatch.setattr(catalog, "CACHE_MAX_BYTES", 1000)
    assert same(catalog.load_catalog(BRIGHT), right) and len(seen) == 2


def test_an_edit_in_range_is_what_whoever_can_write_the_folder_can_do(xdg):
    """The folder is the user's own (``pads_models.cache``): a value edited in range there is
    read back, as an edited Computation row is; the cache protects against damage, not
    against its owner."""
    catalog.load_catalog(BRIGHT)
    good = stored(xdg)
    entry(xdg).write_bytes(npz(**{**good, "v_mag": good["v_mag"] + 0.5}))
    assert np.allclose(catalog.load_catalog(BRIGHT).v_mag, good["v_mag"] + 0.5)


def test_a_new_parser_is_a_new_key(xdg, monkeypatch):
    catalog.load_catalog(BRIGHT)
    monkeypatch.setattr(catalog, "_code_digest", lambda: b"another version of the parser")
    seen = parses(monkeypatch)
    catalog.load_catalog(BRIGHT)
    assert seen == [str(BRIGHT)] and len(list((xdg / "pads" / "catalog").glob("*.npz"))) == 2


def test_the_header_is_kept(xdg, tmp_path):
    path = tmp_path / "mean.csv"
    path.write_text(
        "# pads-catalog/1\n# title: Mean frame\n# frame: mean\n# equinox: B1950.0\n"
        "id,ra_deg,dec_deg,mag_inst\nA,10,20,1\nB,30,-40,2.5\n"
    )
    first = catalog.load_catalog(path)
    header = json.loads(str(stored(xdg)["header"][()]))
    assert header == {"title": "Mean frame", "frame": "mean", "equinox": "B1950.0"}
    again = catalog.load_catalog(path)
    assert same(first, again) and again.frame == "mean" and again.title == "Mean frame"


def test_a_catalogue_whose_entry_would_be_too_large_is_not_kept(xdg, tmp_path, monkeypatch):
    """A text column is stored as wide as its longest cell: one 2 000-character name among
    200 stars would take 1.6 MB for a 14 kB file; beyond ``CACHE_MAX_BYTES`` the catalogue is
    read and not kept (not an allocation of the product of the two, however large)."""
    rows = [f"S{i},{i},{i % 90},1.0,{'x' * (2000 if i == 7 else 3)}" for i in range(200)]
    path = tmp_path / "long.csv"
    path.write_text("id,ra_deg,dec_deg,mag_inst,name\n" + "\n".join(rows) + "\n")
    monkeypatch.setattr(catalog, "CACHE_MAX_BYTES", 1_000_000)
    seen = parses(monkeypatch)
    first = catalog.load_catalog(path)
    assert len(first) == 200 and len(first.names[7]) == 2000
    assert not list((xdg / "pads" / "catalog").glob("*"))
    assert same(catalog.load_catalog(path), first) and len(seen) == 2
    monkeypatch.setattr(catalog, "CACHE_MAX_BYTES", 2_000_000)
    catalog.load_catalog(path)
    assert same(catalog.load_catalog(path), first) and len(seen) == 3  # kept, then read back
