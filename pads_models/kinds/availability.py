"""The availability kind (Sec. 3.2, Figure 3-1, Table 3-5): star availability along any orbit
for a ``pads-availability/1`` study, what each rule removes, each star's chance of a
wrong-star lock (Sec. 2.3.1), and the choice of an on-board catalogue; the typed result.
For a strapdown tracker (``tracker.type: strapdown``, ``run_strapdown``): the stars in its
field, the exclusions of its boresight, the epochs with an attitude solution and that
solution's 1-sigma errors (``analyses.strapdown_availability``), a result of its own."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from datetime import datetime, timedelta, timezone
from typing import TYPE_CHECKING

from pads_models.errors import PadsError, StudyError
from pads_models.results import Result, internal, optional
from pads_models.units import RAD_PER_ARCSEC, RAD_PER_DEG

if TYPE_CHECKING:
    from pads_models.study.loader import Study

FORMAT = "pads-availability-result/3"
PROGRESS_MIN_EPOCHS = 200_000


@dataclass(frozen=True)
class OrbitSummary:
    type: str
    period_min: float
    radius_km: float
    longitude_deg: float | None = optional()
    perigee_altitude_km: float | None = optional()
    apogee_altitude_km: float | None = optional()
    inclination_deg: float | None = optional()
    eccentricity: float | None = optional()
    ltan_hours: float | None = optional()
    file: str | None = optional()
    title: str | None = optional()
    tle_epoch_jd_utc: float | None = optional()


@dataclass(frozen=True)
class CatalogSummary:
    source: str
    file: str
    title: str
    stars: int
    magnitude: str
    mag_limit: float
    stars_kept: int


@dataclass(frozen=True)
class SkySummary:
    """The sky of the wrong-star-lock test (Sec. 2.3.1) and what it finds: counts of the
    stars ever available, the mean chance over every available star-epoch."""

    source: str
    file: str
    title: str
    stars: int
    mag_limit: float  # instrument magnitude
    stars_kept: int
    field_half_width_deg: float
    field_half_diagonal_deg: float
    competing_fraction: float  # a neighbour competes when it wins this often or more
    stars_with_neighbours: int
    stars_with_competitors: int
    mean_wrong_lock_fraction: float


@dataclass(frozen=True)
class TrackerSummary:
    outer_limit_deg: float
    inner_limit_deg: float
    C_tracker_from_pads: list[list[float]]  # tracker base axes from PADS axes


@dataclass(frozen=True)
class RuleEffect:
    """What one rule removes: the magnitude limit and the field of regard count stars; the
    sky rules (sun, earth, moon, structure) star-hours inside the field."""

    rule: str
    limit: str
    stars_removed: int | None = optional()
    stars_kept: int | None = optional()
    stars_ever_inside: int | None = optional()
    mean_inside: float | None = optional()
    star_hours_removed: float | None = optional()
    sole_star_hours: float | None = optional()
    fraction_of_in_field: float | None = optional()
    epochs_affected_fraction: float | None = optional()


@dataclass(frozen=True)
class Neighbour:
    """A sky star within the field's half-diagonal of a catalogue star."""

    id: str
    hip: int
    magnitude: float  # instrument magnitude
    separation_deg: float
    beats_fraction: float  # P(its pulse is the larger) when both are in the field


@dataclass(frozen=True)
class StarAvailability:
    """One star's availability and, with a sky (else None), its wrong-star-lock test: the
    sky stars within the field's half-diagonal, the nearest that competes, and over its
    available epochs the fraction with a neighbour in the field and the chance of a wrong
    lock (mean, largest; None if never available)."""

    id: str
    name: str
    hip: int
    magnitude: float
    fraction: float  # of the span available
    in_field_fraction: float
    removed: dict[str, float]  # rule -> fraction of the span it excludes the star
    neighbours: int | None
    competing_neighbours: int | None
    nearest_competitor: Neighbour | None
    neighbour_in_field_fraction: float | None
    mean_wrong_lock_fraction: float | None
    max_wrong_lock_fraction: float | None


@dataclass(frozen=True)
class SelectedStar:
    id: str
    name: str
    hip: int
    magnitude: float
    in_table_3_5: bool


@dataclass(frozen=True)
class ExcludedStar:
    """A star the selection left out: its mean wrong-lock chance is over the maximum."""

    id: str
    name: str
    hip: int
    magnitude: float
    mean_wrong_lock_fraction: float
    reason: str


@dataclass(frozen=True)
class Table35Overlap:
    chosen_in_table: int
    table_stars: int
    table_not_chosen: list[str]


@dataclass(frozen=True)
class CatalogSelection:
    max_stars: int
    target_available: int
    n_stars: int
    coverage: float
    full_catalog_coverage: float
    longest_gap_s: float
    mean_available: float
    min_available: int
    histogram: dict[str, float]
    stars: list[SelectedStar]
    table_3_5_overlap: Table35Overlap
    max_wrong_lock_fraction: float | None  # None without a sky
    excluded: list[ExcludedStar]


@dataclass(frozen=True)
class AvailabilityRequirements:
    """The study's requirements (``requirement.*``; None: not stated) and the verdicts."""

    min_available: int | None
    min_available_met: bool | None
    min_separated_fraction: float | None
    min_separated_fraction_met: bool | None
    max_gap_s: float | None
    max_gap_met: bool | None

    @property
    def met(self) -> bool | None:
        verdicts = [
            v
            for v in (self.min_available_met, self.min_separated_fraction_met, self.max_gap_met)
            if v is not None
        ]
        return all(verdicts) if verdicts else None


@dataclass
class AvailabilityResult(Result):
    kind = "availability"

    format: str
    title: str
    study: str
    orbit: OrbitSummary
    start_utc: str
    duration_s: float
    step_s: float
    n_epochs: int
    catalog: CatalogSummary
    sky: SkySummary | None
    tracker: TrackerSummary
    separation_deg: float
    histogram: dict[str, float]  # P(N), N as text
    mean_available: float
    min_available: int
    max_available: int
    fraction_ge3_separated: float
    longest_gap_s: float
    rules: list[RuleEffect]
    stars: list[StarAvailability]
    selection: CatalogSelection | None
    requirements: AvailabilityRequirements
    overrides: list[str]
    analysis: object = internal()  # analyses.availability.Availability
    selected: object = internal()  # analyses.availability.Selection
    star_catalog: object = internal()
    sky_used: object = internal()  # UsedSky, or None
    magnitudes: object = internal()
    names: object = internal()
    selected_catalog_text: str | None = internal()

    def summary(self) -> dict:
        return {
            "n_epochs": self.n_epochs,
            "mean_available": self.mean_available,
            "min_available": self.min_available,
            "fraction_ge3_separated": self.fraction_ge3_separated,
            "longest_gap_s": self.longest_gap_s,
            "orbit": self.orbit.type,
            "catalog": self.catalog.source,
            "requirements_met": self.requirements.met,
        }

    def table_columns(self) -> dict:
        from pads_models.render import availability as render

        return render.table_columns(self)

    def figures(self) -> dict:
        from pads_models.render import availability as render

        return {"availability.png": render.figure(self)}

    def write(self, sink) -> None:
        super().write(sink)
        if self.selected_catalog_text and getattr(sink, "stores_files", True):
            sink.path("selected_catalog.csv").write_text(self.selected_catalog_text)

    def text(self, fmt: str = "table", catalog_out: str | None = None) -> str:
        from pads_models.render import availability as render

        return render.text(self, catalog_out, self.run_id is not None)


# --------------------------------------------------------------------------- running


def run(
    study: Study, sink=None, *, execution=None, progress=None, select: bool = False
) -> AvailabilityResult:
    """Availability over the span of a validated study, with each star's wrong-star-lock test
    against the study's sky (and, with ``select``, an on-board catalogue chosen to keep three
    separated stars available, leaving out stars likely to give a wrong lock).  A strapdown
    tracker's study (``tracker.type: strapdown``) goes to ``run_strapdown``."""
    from pads_models.analyses import availability as av
    from pads_models.ground import catalog

    model = study.model
    if model.tracker.type == "strapdown":
        return run_strapdown(study, sink, progress=progress, select=select)
    span = model.span
    s = study.sky(
        model.orbit,
        span.start,
        span.duration,
        model.catalog,
        model.tracker,
        model.exclusions,
        model.requirement.separation,
    )
    try:
        t_s = av.span_times(span.duration, span.step)
    except ValueError as exc:
        raise StudyError(study.file, str(exc), "span") from None
    jd_mid = s.epoch.jd_tt_at(0.5 * span.duration)
    stars_eci = catalog.directions_eci(s.catalog, jd_mid)
    sky = search_sky(study, s, jd_mid)
    C_tracker_from_pads = _mount(model)
    report = progress_callback(progress, len(t_s))
    try:
        result = av.analyse(
            s.orbit,
            C_tracker_from_pads,
            stars_eci,
            s.magnitudes,
            s.mag_limit,
            s.rules,
            t_s,
            select,
            report,
            span.step,
            sky=sky.search if sky else None,
        )
    except ValueError as exc:  # SGP4 failing during the span
        raise StudyError(study.file, str(exc), "orbit") from None
    selection = choose(result, stars_eci, s, model.selection) if select else None
    out = build_result(study, s, C_tracker_from_pads, result, selection, sky)
    if sink is not None:
        out.write(sink)
    return out


def progress_callback(progress, n_epochs: int):
    """The analysis' progress callback (epochs done in a chunk) reporting (done, total) to
    ``progress`` on spans of at least PROGRESS_MIN_EPOCHS epochs; else None."""
    if progress is None or n_epochs < PROGRESS_MIN_EPOCHS:
        return None

    def report(n):
        report.done += n
        progress(report.done, n_epochs)

    report.done = 0
    return report


@dataclass(frozen=True)
class UsedSky:
    """The sky of a run: the file's label and catalogue, its stars brighter than the limit
    (``stars``, a StarCatalog) and the analysis' ``SearchSky`` of them."""

    label: str
    catalog: object
    stars: object
    search: object


def choose(result, stars_eci, s, sel):
    """The on-board catalogue selection (``analyses.availability.select_catalog``) of an
    availability ``result`` kept with its pairs, over the catalogue ``stars_eci`` of the sky
    ``s`` (``study.environment.Sky``), with the options of a ``SelectionSpec`` (or anything
    with ``max_stars``, ``target_available``, ``max_wrong_lock``): stars over the maximum
    wrong-lock chance are not chosen."""
    from pads_models.analyses import availability as av

    return av.select_catalog(
        result,
        stars_eci,
        s.magnitudes,
        s.rules.separation_rad,
        sel.max_stars,
        sel.target_available,
        _over_max_wrong_lock(result, sel.max_wrong_lock),
    )


def search_sky(
    study: Study,
    s,
    jd_tt: float,
    spec=None,
    cspec=None,
    search=None,
    key: str = "sky.source",
) -> UsedSky | None:
    """The study's ``sky:`` (or ``spec``, with the catalogue section ``cspec``; None for
    ``source: none``): instrument magnitudes, with the catalogue's colour model, for the
    sky stars and the catalogue stars (a catalogue star without one takes the magnitude it
    is selected on); the search field of ``search`` (a ``SearchConfig``; default the
    SSU's)."""
    from pathlib import Path

    import numpy as np

    from pads_models.analyses.availability import SearchSky
    from pads_models.data import shown
    from pads_models.ground import catalog
    from pads_models.hardware.star_search import SearchConfig

    spec, cspec = spec or study.model.sky, cspec or study.model.catalog
    if spec.source == "none":
        return None
    cat, label = (
        (s.catalog, s.catalog_label)
        if spec.source == cspec.source
        else study.load_catalog(spec, key)
    )
    mags = cat.magnitudes("instrument", cspec.color_coefficient, cspec.instrument_offset)
    if np.isnan(mags).all():
        raise PadsError(
            f"{shown(Path(cat.source))}: no instrument magnitudes: the catalog has "
            f"no mag_inst, or v_mag and bv, values ({key} = {spec.source!r})"
        )
    keep = np.flatnonzero(mags <= spec.mag_limit)
    stars = cat.subset(keep)
    own = s.catalog.magnitudes("instrument", cspec.color_coefficient, cspec.instrument_offset)
    return UsedSky(
        label,
        cat,
        stars,
        SearchSky(
            catalog.directions_eci(stars, jd_tt),
            mags[keep],
            stars.hip,
            np.where(np.isnan(own), s.magnitudes, own),
            s.catalog.hip,
            search or SearchConfig(),
        ),
    )


def _over_max_wrong_lock(result, max_wrong_lock: float):
    mean = result.mean_wrong_lock
    return None if mean is None else mean > max_wrong_lock


def _mount(model):
    from pads_models.ground.tracker_geometry import tracker_mount

    return tracker_mount(model.tracker.boresight, model.tracker.outer_axis)


def star_names(cat):
    """Star names, completed from Table 3-5 by HIP number where the catalogue has none."""
    from pads_models.ground import catalog

    names = cat.names.copy()
    if cat.source != str(catalog.BUILTIN["table-3-5"]):
        table = catalog.builtin("table-3-5")
        by_hip = dict(zip(table.hip.tolist(), table.names.tolist(), strict=True))
        for i in range(len(cat)):
            if not names[i] and cat.hip[i] in by_hip:
                names[i] = by_hip[cat.hip[i]]
    return names


def orbit_summary(orbit_obj, spec) -> OrbitSummary:
    from pads_models.ground import astro

    r, _ = orbit_obj.state_eci([0.0])
    extra = {}
    if spec.type == "geo":
        extra["longitude_deg"] = math.degrees(spec.longitude)
    if hasattr(orbit_obj, "i_rad"):
        a_m, e = orbit_obj.a_m, orbit_obj.e
        extra.update(
            perigee_altitude_km=(a_m * (1 - e) - astro.R_EARTH_M) / 1e3,
            apogee_altitude_km=(a_m * (1 + e) - astro.R_EARTH_M) / 1e3,
            inclination_deg=math.degrees(orbit_obj.i_rad),
            eccentricity=e,
        )
    if spec.type == "leo-sso":
        extra["ltan_hours"] = spec.ltan / 3600.0
    if spec.type == "tle":
        extra.update(
            file=spec.file, title=orbit_obj.title, tle_epoch_jd_utc=orbit_obj.tle_epoch_jd_utc
        )
    return OrbitSummary(
        spec.type, orbit_obj.period_s / 60.0, float(math.hypot(*r[0])) / 1e3, **extra
    )


def _fraction(count, n) -> float:
    return float(count) / n if n else 0.0


def build_result(
    study: Study, s, C_tracker_from_pads, result, selection, sky: UsedSky | None = None
) -> AvailabilityResult:
    import numpy as np

    model, rules, n = study.model, s.rules, result.n_epochs
    cat, mags = s.catalog, s.magnitudes

    def deg(rad):
        return rad / RAD_PER_DEG

    names = star_names(cat)
    kept = result.kept
    lock = _lock_fields(result, sky)
    stars = []
    for j in np.argsort(-result.available, kind="stable"):
        if result.in_field[j] == 0:
            continue
        i = kept[j]
        stars.append(
            StarAvailability(
                str(cat.ids[i]),
                str(names[i]),
                int(cat.hip[i]),
                float(mags[i]),
                _fraction(result.available[j], n),
                _fraction(result.in_field[j], n),
                {r: _fraction(result.removed[r][j], n) for r in result.removed},
                **lock(j),
            )
        )
    in_field_total = int(result.in_field.sum())
    step_h = result.step_s / 3600.0
    limits = {
        "sun": f"{deg(rules.sun_exclusion_rad):g} deg",
        "earth": f"limb + {rules.earth_limb_height_m / 1e3:g} km",
        "moon": f"{deg(rules.moon_exclusion_rad):g} deg",
        "structure": f"{deg(rules.structure_margin_rad):g} deg clearance, "
        f"{len(rules.structure)} zone(s)",
    }
    effects = [
        RuleEffect(
            "magnitude",
            f"{model.catalog.mag_limit:g} ({model.catalog.magnitude})",
            stars_removed=int(len(cat) - len(kept)),
            stars_kept=int(len(kept)),
        ),
        RuleEffect(
            "field_of_regard",
            f"outer +/-{deg(rules.outer_limit_rad):g} deg, "
            f"inner +/-{deg(rules.inner_limit_rad):g} deg",
            stars_ever_inside=int((result.in_field > 0).sum()),
            mean_inside=in_field_total / n,
        ),
    ]
    for rule in result.removed:
        removed = int(result.removed[rule].sum())
        effects.append(
            RuleEffect(
                rule,
                limits[rule],
                star_hours_removed=removed * step_h,
                sole_star_hours=int(result.sole[rule].sum()) * step_h,
                fraction_of_in_field=_fraction(removed, in_field_total),
                epochs_affected_fraction=_fraction(result.epochs_affected[rule], n),
            )
        )
    chosen = (
        selection_summary(cat, names, mags, result, selection, model.selection, sky)
        if selection
        else None
    )
    return AvailabilityResult(
        format=FORMAT,
        title=model.title,
        study=study.name,
        orbit=orbit_summary(s.orbit, model.orbit),
        start_utc=s.epoch.utc,
        duration_s=model.span.duration,
        step_s=model.span.step,
        n_epochs=n,
        catalog=CatalogSummary(
            model.catalog.source,
            s.catalog_label,
            cat.title,
            len(cat),
            model.catalog.magnitude,
            model.catalog.mag_limit,
            int(len(kept)),
        ),
        sky=_sky_summary(model.sky, sky, result),
        tracker=TrackerSummary(
            deg(rules.outer_limit_rad), deg(rules.inner_limit_rad), C_tracker_from_pads.tolist()
        ),
        separation_deg=deg(rules.separation_rad),
        histogram={str(k): v for k, v in result.histogram().items()},
        mean_available=result.mean_available,
        min_available=result.min_available,
        max_available=result.max_available,
        fraction_ge3_separated=result.fraction_separated,
        longest_gap_s=result.longest_gap_s,
        rules=effects,
        stars=stars,
        selection=chosen,
        requirements=_requirements(model.requirement, result),
        overrides=list(study.overrides),
        analysis=result,
        selected=selection,
        star_catalog=cat,
        sky_used=sky,
        magnitudes=mags,
        names=names,
        selected_catalog_text=selected_catalog_text(
            s,
            result,
            selection,
            names,
            f"selected by `pads availability --select-catalog` from {s.catalog.title}\n"
            f"study {study.name}, span from {s.epoch.utc}",
        )
        if selection
        else None,
    )


def neighbour(sky: UsedSky, result, j: int, k: int) -> Neighbour:
    """The k-th sky neighbour of kept star j."""
    w = result.wrong_lock
    i = int(w.neighbours[j, k])
    return Neighbour(
        str(sky.stars.ids[i]),
        int(sky.stars.hip[i]),
        float(sky.search.magnitudes[i]),
        float(w.separation_rad[j, k] / RAD_PER_DEG),
        float(w.beats[j, k]),
    )


def _lock_fields(result, sky: UsedSky | None):
    """The wrong-lock fields of StarAvailability for kept star j."""
    w, mean = result.wrong_lock, result.mean_wrong_lock

    def fields(j):
        if w is None:
            return dict.fromkeys(
                (
                    "neighbours",
                    "competing_neighbours",
                    "nearest_competitor",
                    "neighbour_in_field_fraction",
                    "mean_wrong_lock_fraction",
                    "max_wrong_lock_fraction",
                )
            )
        competing = w.competing[j].nonzero()[0]  # nearest first
        available = int(result.available[j])
        return dict(
            neighbours=int((w.neighbours[j] >= 0).sum()),
            competing_neighbours=len(competing),
            nearest_competitor=neighbour(sky, result, j, competing[0]) if len(competing) else None,
            neighbour_in_field_fraction=_fraction(w.epochs_in_field[j], available)
            if available
            else None,
            mean_wrong_lock_fraction=float(mean[j]) if available else None,
            max_wrong_lock_fraction=float(w.chance_max[j]) if available else None,
        )

    return fields


def _sky_summary(spec, sky: UsedSky | None, result) -> SkySummary | None:
    from pads_models.analyses.availability import COMPETING_PROBABILITY

    if sky is None:
        return None
    w, search = result.wrong_lock, sky.search.search
    ever = result.available > 0
    return SkySummary(
        spec.source,
        sky.label,
        sky.catalog.title,
        len(sky.catalog),
        spec.mag_limit,
        len(sky.stars),
        search.field_half_width_rad / RAD_PER_DEG,
        search.field_half_diagonal_rad / RAD_PER_DEG,
        COMPETING_PROBABILITY,
        int((ever & (w.neighbours[:, 0] >= 0)).sum()),
        int((ever & w.competing.any(1)).sum()),
        _fraction(w.chance_sum.sum(), int(result.available.sum())),
    )


def _requirements(req, result) -> AvailabilityRequirements:
    return requirements_of(
        req, result.min_available, result.fraction_separated, result.longest_gap_s
    )


def requirements_of(
    req, min_available: int, fraction: float, longest_gap_s: float
) -> AvailabilityRequirements:
    """The verdicts on the least number of stars (available; for a strapdown tracker, in its
    field), the fraction of the span with three separated stars (a strapdown tracker: with a
    solution) and the longest gap (outage)."""

    def met(value, ok):
        return None if value is None else bool(ok(value))

    return AvailabilityRequirements(
        req.min_available,
        met(req.min_available, lambda v: min_available >= v),
        req.min_separated_fraction,
        met(req.min_separated_fraction, lambda v: fraction >= v - 1e-12),
        req.max_gap,
        met(req.max_gap, lambda v: longest_gap_s <= v),
    )


def selection_summary(cat, names, mags, result, sel, spec, sky) -> CatalogSelection:
    """The chosen stars ``sel`` (an ``analyses.availability.Selection`` of ``result``) with
    their names and magnitudes, the coverage and what was left out (``spec``: the selection
    options, ``sky``: the UsedSky of the wrong-lock test or None)."""
    import numpy as np

    from pads_models.ground import catalog

    table = catalog.builtin("table-3-5")
    idx = result.kept[sel.stars]
    table_hips = set(table.hip.tolist())
    chosen_hip = {int(h) for h in cat.hip[idx] if h}
    in_table = [int(h) in table_hips for h in cat.hip[idx]]
    counts = np.bincount(sel.n_available)
    return CatalogSelection(
        max_stars=spec.max_stars,
        target_available=spec.target_available,
        n_stars=int(len(idx)),
        coverage=sel.coverage,
        full_catalog_coverage=result.fraction_separated,
        longest_gap_s=sel.longest_gap_s,
        mean_available=float(sel.n_available.mean()),
        min_available=int(sel.n_available.min()),
        histogram={str(k): float(c) / len(sel.n_available) for k, c in enumerate(counts) if c},
        stars=[
            SelectedStar(str(cat.ids[i]), str(names[i]), int(cat.hip[i]), float(mags[i]), t)
            for i, t in zip(idx, in_table, strict=True)
        ],
        table_3_5_overlap=Table35Overlap(
            int(sum(in_table)),
            len(table),
            [
                str(nm)
                for h, nm in zip(table.hip, table.names, strict=True)
                if int(h) not in chosen_hip
            ],
        ),
        max_wrong_lock_fraction=spec.max_wrong_lock if sky else None,
        excluded=_excluded(cat, names, mags, result, spec.max_wrong_lock, sky),
    )


def _excluded(cat, names, mags, result, max_wrong_lock: float, sky) -> list[ExcludedStar]:
    """The stars over the maximum wrong-lock chance, worst first, each with the neighbour most
    likely to win."""
    import numpy as np

    mean = result.mean_wrong_lock
    if mean is None:
        return []
    out = []
    over = np.flatnonzero(mean > max_wrong_lock)
    for j in over[np.argsort(-mean[over], kind="stable")]:
        i = result.kept[j]
        nb = neighbour(sky, result, j, int(np.argmax(result.wrong_lock.beats[j])))
        out.append(
            ExcludedStar(
                str(cat.ids[i]),
                str(names[i]),
                int(cat.hip[i]),
                float(mags[i]),
                float(mean[j]),
                f"mean wrong-lock chance {mean[j]:.3g} > {max_wrong_lock:g}: {nb.id} "
                f"({nb.magnitude:.2f} mag, {nb.separation_deg:.3f} deg away) gives the larger "
                f"pulse in {100 * nb.beats_fraction:.3g} % of searches with both in the field",
            )
        )
    return out


def selected_stars(s, result, selection, names):
    """The chosen stars as a StarCatalog (names completed) and their magnitudes."""
    index = result.kept[selection.stars]
    return replace(s.catalog.subset(index), names=names[index]), s.magnitudes[index]


def selected_catalog_text(s, result, selection, names, what: str) -> str:
    """The chosen stars as a catalogue file (``selected_catalog.csv``), its note saying
    ``what`` chose them and the coverage."""
    from pads_models.ground import catalog

    sub = selected_stars(s, result, selection, names)[0]
    note = f"{what}; coverage {100 * selection.coverage:.2f} % (three stars mutually separated)"
    return catalog.catalog_csv_text(sub, f"On-board catalogue, {len(sub)} stars", note)


# --------------------------------------------------------------------------- strapdown


STRAPDOWN_FORMAT = "pads-availability-strapdown-result/1"
SELECT_REFUSED = (
    "--select-catalog: on-board catalogue selection is for the gimballed tracker, which "
    "tracks one star at a time; a strapdown tracker (tracker.type: strapdown) uses every "
    "catalogue star in its field"
)


@dataclass(frozen=True)
class StrapdownSummary:
    """The tracker of the run (``tracker.strapdown``)."""

    half_field_deg: float
    mag_limit: float  # in the catalogue's magnitude system (catalog.magnitude)
    min_stars: int
    max_stars: int
    update_rate_hz: float
    star_nea_arcsec: float
    nea_magnitude: float
    sun_exclusion_deg: float
    earth_exclusion_deg: float
    moon_exclusion_deg: float
    boresight_pads: list[float]
    C_tracker_from_pads: list[list[float]]
    stars_to_mag_limit: int  # catalogue stars no fainter than mag_limit


@dataclass(frozen=True)
class Exclusion:
    """One exclusion of the boresight: the epochs it holds and the closest approach (the
    limb angle is negative with the boresight on the Earth's disk)."""

    rule: str
    limit_deg: float
    epochs_fraction: float
    min_angle_deg: float


@dataclass(frozen=True)
class Outage:
    """A run of epochs without a solution; ``cause`` the rules of any of its epochs
    (sun, earth, moon exclusion; stars: fewer than min_stars in the field), joined by '+'."""

    start_utc: str
    start_s: float
    duration_s: float
    cause: str


@dataclass
class StrapdownAvailabilityResult(Result):
    kind = "availability"

    format: str
    title: str
    study: str
    tracker_type: str
    orbit: OrbitSummary
    start_utc: str
    duration_s: float
    step_s: float
    n_epochs: int
    catalog: CatalogSummary
    tracker: StrapdownSummary
    histogram: dict[str, float]  # P(N stars in the field), N as text
    mean_stars_in_field: float
    min_stars_in_field: int
    max_stars_in_field: int
    mean_stars_used: float
    solution_fraction: float
    too_few_stars_fraction: float
    exclusions: list[Exclusion]
    outage_count: int
    longest_outage_s: float
    total_outage_s: float
    outages: list[Outage]
    cross_boresight_median_arcsec: float | None
    cross_boresight_p95_arcsec: float | None
    cross_boresight_max_arcsec: float | None
    about_boresight_median_arcsec: float | None
    about_boresight_p95_arcsec: float | None
    about_boresight_max_arcsec: float | None
    requirements: AvailabilityRequirements
    overrides: list[str]
    analysis: object = internal()  # analyses.strapdown_availability.StrapdownAvailability

    def summary(self) -> dict:
        return {
            "n_epochs": self.n_epochs,
            "tracker_type": self.tracker_type,
            "mean_stars_in_field": self.mean_stars_in_field,
            "min_stars_in_field": self.min_stars_in_field,
            "solution_fraction": self.solution_fraction,
            "longest_outage_s": self.longest_outage_s,
            "cross_boresight_median_arcsec": self.cross_boresight_median_arcsec,
            "about_boresight_median_arcsec": self.about_boresight_median_arcsec,
            "orbit": self.orbit.type,
            "catalog": self.catalog.source,
            "requirements_met": self.requirements.met,
        }

    def table_columns(self) -> dict:
        from pads_models.render import strapdown_availability as render

        return render.table_columns(self)

    def figures(self) -> dict:
        from pads_models.render import strapdown_availability as render

        return {"availability.png": render.figure(self)}

    def text(self, fmt: str = "table", **_) -> str:
        from pads_models.render import strapdown_availability as render

        return render.text(self)


def run_strapdown(study: Study, sink=None, *, progress=None, select: bool = False):
    """The strapdown tracker's availability over the span of a validated study."""
    import numpy as np

    from pads_models.analyses import availability as av
    from pads_models.analyses import strapdown_availability as sa
    from pads_models.ground import catalog

    if select:
        raise PadsError(SELECT_REFUSED)
    model = study.model
    span = model.span
    s = study.sky(
        model.orbit, span.start, span.duration, model.catalog, model.tracker, model.exclusions
    )
    try:
        t_s = av.span_times(span.duration, span.step)
    except ValueError as exc:
        raise StudyError(study.file, str(exc), "span") from None
    stars_eci = catalog.directions_eci(s.catalog, s.epoch.jd_tt_at(0.5 * span.duration))
    C = _mount(model)
    config = model.tracker.strapdown.config(C)
    mags = np.where(np.asarray(s.magnitudes) <= s.mag_limit, s.magnitudes, np.inf)
    report = progress_callback(progress, len(t_s))
    try:
        result = sa.analyse(s.orbit, config, stars_eci, mags, t_s, span.step, report)
    except ValueError as exc:  # SGP4 failing during the span
        raise StudyError(study.file, str(exc), "orbit") from None
    out = build_strapdown_result(study, s, config, result)
    if sink is not None:
        out.write(sink)
    return out


def _utc_at(start_utc: str, t_s: float) -> str:
    start = datetime.fromisoformat(start_utc.replace("Z", "+00:00"))
    return (
        (start + timedelta(seconds=float(t_s)))
        .astimezone(timezone.utc)
        .strftime("%Y-%m-%dT%H:%M:%SZ")
    )


def _stats(values_rad) -> tuple[float | None, float | None, float | None]:
    """Median, 95th percentile and largest (arcsec) of the finite values; None without."""
    import numpy as np

    v = values_rad[np.isfinite(values_rad)] / RAD_PER_ARCSEC
    if not v.size:
        return None, None, None
    return float(np.median(v)), float(np.percentile(v, 95)), float(v.max())


def build_strapdown_result(study: Study, s, config, result) -> StrapdownAvailabilityResult:
    import numpy as np

    model, n = study.model, result.n_epochs
    mags = np.asarray(s.magnitudes, float)
    kept = int((mags <= s.mag_limit).sum())
    limits = {
        "sun": config.sun_exclusion_rad,
        "earth": config.earth_exclusion_rad,
        "moon": config.moon_exclusion_rad,
    }
    angles = {
        "sun": result.sun_angle_rad,
        "earth": result.limb_angle_rad,
        "moon": result.moon_angle_rad,
    }
    outages = [
        Outage(
            _utc_at(s.epoch.utc, result.t_s[a]),
            float(result.t_s[a]),
            length * result.step_s,
            "+".join(causes),
        )
        for a, length, causes in result.outages()
    ]
    lengths = [o.duration_s for o in outages]
    cross = _stats(result.cross_sigma_rad)
    about = _stats(result.about_sigma_rad)
    return StrapdownAvailabilityResult(
        format=STRAPDOWN_FORMAT,
        title=model.title,
        study=study.name,
        tracker_type="strapdown",
        orbit=orbit_summary(s.orbit, model.orbit),
        start_utc=s.epoch.utc,
        duration_s=model.span.duration,
        step_s=model.span.step,
        n_epochs=n,
        catalog=CatalogSummary(
            model.catalog.source,
            s.catalog_label,
            s.catalog.title,
            len(s.catalog),
            model.catalog.magnitude,
            model.catalog.mag_limit,
            kept,
        ),
        tracker=StrapdownSummary(
            config.half_field_rad / RAD_PER_DEG,
            config.mag_limit,
            config.min_stars,
            config.max_stars,
            config.update_rate_hz,
            config.star_nea_rad / RAD_PER_ARCSEC,
            config.nea_magnitude,
            config.sun_exclusion_rad / RAD_PER_DEG,
            config.earth_exclusion_rad / RAD_PER_DEG,
            config.moon_exclusion_rad / RAD_PER_DEG,
            list(map(float, model.tracker.boresight)),
            np.asarray(config.C_tracker_from_pads).tolist(),
            int(((mags <= s.mag_limit) & (mags <= config.mag_limit)).sum()),
        ),
        histogram={str(k): v for k, v in result.histogram().items()},
        mean_stars_in_field=float(result.n_field.mean()),
        min_stars_in_field=int(result.n_field.min()),
        max_stars_in_field=int(result.n_field.max()),
        mean_stars_used=float(result.n_used.mean()),
        solution_fraction=float(result.solution.mean()),
        too_few_stars_fraction=float(result.too_few.mean()),
        exclusions=[
            Exclusion(
                rule,
                limits[rule] / RAD_PER_DEG,
                float(result.excluded[rule].mean()),
                float(angles[rule].min() / RAD_PER_DEG),
            )
            for rule in limits
        ],
        outage_count=len(outages),
        longest_outage_s=max(lengths, default=0.0),
        total_outage_s=float(sum(lengths)),
        outages=outages,
        cross_boresight_median_arcsec=cross[0],
        cross_boresight_p95_arcsec=cross[1],
        cross_boresight_max_arcsec=cross[2],
        about_boresight_median_arcsec=about[0],
        about_boresight_p95_arcsec=about[1],
        about_boresight_max_arcsec=about[2],
        requirements=requirements_of(
            model.requirement,
            int(result.n_field.min()),
            float(result.solution.mean()),
            max(lengths, default=0.0),
        ),
        overrides=list(study.overrides),
        analysis=result,
    )


# --------------------------------------------------------------------------- stored runs


def overlay(ax, entries: list) -> str:
    """Stored runs overlaid (``Kind.overlay_figure``): P(N), bars side by side."""
    import numpy as np

    from pads_models.render.overlay import axes, label, offset, table

    for i, e in enumerate(entries):
        h = table(e, "histogram")
        dx, width = offset(i, len(entries))
        ax.bar(np.asarray(h["n"]) + dx, h["fraction"], width, color=f"C{i % 10}", label=label(e))
    return axes(ax, "number of available stars N", "P(N)", "Figure 3-1", "linear")


def requirement_rows(result: dict) -> list[list]:
    """[requirement, value, limit, verdict] rows of a stored result (``pads report``)."""
    req = result.get("requirements")
    if not isinstance(req, dict):
        return []
    rows = (
        (
            ("min_available", "min_stars_in_field", "minimum stars in the field"),
            ("min_separated_fraction", "solution_fraction", "fraction with a solution"),
            ("max_gap", "longest_outage_s", "longest outage (s)"),
        )
        if result.get("tracker_type") == "strapdown"
        else (
            ("min_available", "min_available", "minimum stars available"),
            (
                "min_separated_fraction",
                "fraction_ge3_separated",
                "fraction with 3 separated stars",
            ),
            ("max_gap", "longest_gap_s", "longest gap (s)"),
        )
    )
    limits = {"min_available": "min_available", "max_gap": "max_gap_s"}
    return [
        [name, result.get(value), req.get(limits.get(key, key)), req.get(f"{key}_met")]
        for key, value, name in rows
    ]


RESULT = AvailabilityResult
