"""The Section 3.1 error budget against the report's Tables 3-1 to 3-4 (report-reading.md Sec. 7).

Tolerances: values the report prints to two decimals are checked to +/-0.005 arcsec (half a
unit in the last printed digit); the four-decimal vectors of report-reading.md Sec. 7.6 to +/-5e-4.
"""

import math
import textwrap

import matplotlib.colors as mcolors
import pytest

import pads_models as pads
from pads_models.analyses.budget import rollup
from pads_models.render.budget import TREE_COLOURS
from pads_models.study.loader import load_study
from pads_models.units import ARCSEC_PER_RAD

from .conftest import BASELINE, TABLE_3_1

PRINTED = 0.005  # half a unit in the report's second decimal
GOLDEN = 5e-4  # report-reading.md Sec. 7.6: 4-decimal vectors


def roll(study, as_reported=False):
    return rollup(study.model.to_budget(), as_reported)


def sig(r, node_id):
    return r.node(node_id).sigma_rad * ARCSEC_PER_RAD


@pytest.fixture(scope="module")
def baseline():
    """Table 3-1 as the report adds it (Computation at its 0.5 allowance)."""
    return load_study(TABLE_3_1, "budget")


def variant(tmp_path, body: str, overrides=()):
    """Table 3-1 with nodes replaced (a study file with ``base:``)."""
    path = tmp_path / "variant.yaml"
    path.write_text(f"schema: pads-budget/1\nbase: {TABLE_3_1}\n" + textwrap.dedent(body))
    return roll(load_study(path, "budget", overrides))


def test_table_3_1_computed(baseline):
    r = roll(baseline)
    assert sig(r, "sta") == pytest.approx(1.7295, abs=GOLDEN)  # Table 3-2 prints 1.73
    assert sig(r, "sea") == pytest.approx(0.6024, abs=GOLDEN)  # Table 3-3 prints 0.6
    assert sig(r, "gra") == pytest.approx(1.2410, abs=GOLDEN)  # Table 3-4 prints 1.24
    assert sig(r, "rba") == sig(r, "computation") == pytest.approx(0.5)
    assert r.total.sigma_rad * ARCSEC_PER_RAD == pytest.approx(2.3225, abs=GOLDEN)  # prints 2.32
    # Table 3-1 prints "3.6"
    assert r.total.children_allocation_rad * ARCSEC_PER_RAD == pytest.approx(3.5721, abs=GOLDEN)
    assert r.budget.requirement_rad * ARCSEC_PER_RAD == pytest.approx(3.6)  # 0.001 deg
    assert r.requirement_met
    assert r.unallocated_reserve_rad * ARCSEC_PER_RAD == pytest.approx(0.447, abs=0.001)


def test_table_3_4_gyro_rows(baseline):
    r = roll(baseline)
    expected = {
        "gra_bias": 0.6,
        "gra_random_drift": 0.9,
        "gra_scale_factor": 0.54,
        "gra_pulse_weight": 0.1,
    }
    for node_id, value in expected.items():
        assert sig(r, node_id) == pytest.approx(value, abs=PRINTED), node_id
    # 10 arcsec x 1.5 deg = 0.262; the report prints 0.27 (as if 10 arcsec were 50 urad)
    assert sig(r, "gra_ia_alignment") == pytest.approx(10 / ARCSEC_PER_RAD * 5400, rel=1e-12)


def test_report_check_flags_exactly_the_three_known_discrepancies(baseline):
    r = roll(baseline)
    flagged = {n.id: n.report_diffs for n in (r.total, *r.nodes) if n.report_diffs}
    assert set(flagged) == {"gra", "gra_ia_alignment", "total"}
    assert len(flagged["gra"]) == 2  # sigma 1.25 vs 1.241 and var 1.56 vs 1.540
    assert flagged["total"] == ("sigma 2.33 vs computed 2.323",)


def test_as_reported_reproduces_the_printed_numbers(baseline):
    r = roll(baseline, as_reported=True)
    assert round(r.total.sigma_rad * ARCSEC_PER_RAD, 2) == 2.33
    # RSS of 1.73 ...
    assert (r.total.sigma_rad * ARCSEC_PER_RAD) ** 2 == pytest.approx(5.415, abs=5e-4)
    assert sig(r, "gra") == pytest.approx(1.25)
    assert sig(r, "gra_ia_alignment") == pytest.approx(0.27)
    assert (sig(r, "sta"), sig(r, "sea")) == (pytest.approx(1.73), pytest.approx(0.6))
    # the flags still compare physics with print
    assert {n.id for n in (r.total, *r.nodes) if n.report_diffs} == {
        "gra",
        "gra_ia_alignment",
        "total",
    }


def test_variance_shares_and_top_contributors(baseline):
    r = roll(baseline)
    top = r.top_contributors(2)
    assert [n.id for n, _ in top] == ["ssu_nea", "gra_random_drift"]
    assert 100 * top[0][0].var_share == pytest.approx(26.7, abs=0.05)
    assert top[0][1] * ARCSEC_PER_RAD == pytest.approx(1.99, abs=PRINTED)
    assert 100 * top[1][0].var_share == pytest.approx(15.0, abs=0.05)
    assert top[1][1] * ARCSEC_PER_RAD == pytest.approx(2.14, abs=PRINTED)
    assert sum(n.var_share for n in r.leaves()) == pytest.approx(1.0)


def test_margins(baseline):
    r = roll(baseline)
    assert r.total.margin_rad * ARCSEC_PER_RAD == pytest.approx(3.6 - 2.3225, abs=GOLDEN)
    assert r.total.headroom_rad * ARCSEC_PER_RAD == pytest.approx(
        math.sqrt(3.6**2 - 2.3225**2), abs=GOLDEN
    )
    gra = r.node("gra")
    assert gra.margin_rad * ARCSEC_PER_RAD == pytest.approx(0.759, abs=0.001)
    assert not any(n.over_allocation for n in r.nodes)


# report-reading.md Sec. 7.6 what-if vectors: (overrides, bias, random drift, SF, IA, GRA, total)
WHAT_IFS = [
    (["update_interval=30 s"], 0.06, 0.09, 0.054, 0.026, 0.159, 1.970),
    (["update_interval=2 min"], 0.24, 0.36, 0.216, 0.105, 0.505, 2.027),
    (["update_interval=10 min"], 1.20, 1.80, 1.080, 0.524, 2.476, 3.160),
    (["limit_cycle_rate=0.01 deg/s"], 0.60, 0.90, 1.080, 0.524, 1.619, 2.545),
    (["limit_cycle_rate=0.0042 deg/s"], 0.60, 0.90, 0.454, 0.220, 1.198, 2.300),
]


@pytest.mark.parametrize("overrides, bias, drift, sf, ia, gra, total", WHAT_IFS)
def test_what_ifs_move_every_gyro_row_by_its_physics(
    baseline, overrides, bias, drift, sf, ia, gra, total
):
    r = roll(baseline.with_overrides(overrides))
    got = [
        sig(r, i)
        for i in ("gra_bias", "gra_random_drift", "gra_scale_factor", "gra_ia_alignment", "gra")
    ] + [r.total.sigma_rad * ARCSEC_PER_RAD]
    assert got == pytest.approx([bias, drift, sf, ia, gra, total], abs=1.5e-3)


def test_ten_minute_update_exceeds_the_gyro_allocation(baseline):
    r = roll(baseline.with_overrides(["update_interval=10 min"]))
    assert r.node("gra").over_allocation
    excess = r.node("gra").sigma_rad - r.node("gra").allocation_rad
    assert excess * ARCSEC_PER_RAD == pytest.approx(0.48, abs=PRINTED)
    assert r.requirement_met


def test_random_walk_convention(baseline):
    """The sqrt(T) reading: 0.9 at 5 min as the report, but 1.273 at 10 min (GRA 2.124)."""
    rw = [
        "gra_random_drift.model=random_walk_over_interval",
        "gra_random_drift.rate=null",
        "gra_random_drift.arw=0.05196 arcsec/sqrt(s)",
    ]
    r5 = roll(baseline.with_overrides(rw))
    assert sig(r5, "gra_random_drift") == pytest.approx(0.90, abs=PRINTED)
    r10 = roll(baseline.with_overrides(rw + ["update_interval=10 min"]))
    assert sig(r10, "gra_random_drift") == pytest.approx(1.273, abs=1e-3)
    assert sig(r10, "gra") == pytest.approx(2.124, abs=1e-3)
    assert r10.total.sigma_rad * ARCSEC_PER_RAD == pytest.approx(2.892, abs=1e-3)


def test_photon_nea_variant_study():
    """Sec. 4.1.1: NEA 1.240 at +3.5 Mv, 0.783 at +2.5 Mv.  The budget model of the NEA
    (``nea_photon``, of the system's photometry) is the baseline's hardware leaf at the
    SSU's sensitivity: the same row, STA and total."""
    study = load_study(BASELINE.parent / "pads_photon_nea.yaml", "budget")
    r = roll(study)
    base = roll(load_study(BASELINE, "budget"))
    assert sig(r, "ssu_nea") == pytest.approx(1.240, abs=1e-3)
    assert sig(r, "ssu_nea") == pytest.approx(sig(base, "ssu_nea"), rel=1e-12)
    assert sig(r, "sta") == pytest.approx(sig(base, "sta"), rel=1e-12)
    assert r.total.sigma_rad == pytest.approx(base.total.sigma_rad, rel=1e-12)
    assert not r.node("ssu_nea").report_diffs  # agrees with the printed 1.24
    r25 = roll(study.with_overrides(["star_magnitude=2.5"]))
    assert sig(r25, "ssu_nea") == pytest.approx(0.783, abs=1e-3)
    moved = sig(r, "sta") ** 2 - sig(r, "ssu_nea") ** 2 + sig(r25, "ssu_nea") ** 2
    assert sig(r25, "sta") == pytest.approx(math.sqrt(moved), rel=1e-9)  # only its own row


@pytest.mark.parametrize(
    "node, node_id, group, value, group_value",
    [
        (
            """{id: ssu_electronic_bias, name: Electronic Bias, model: voltage_offsets,
         terms: [{gain: 3.7, offset: 0.117 mV}, {gain: 0.67, offset: 0.31 mV}],
         scale_factor: 6.67 mV/arcsec}""",
            "ssu_electronic_bias",
            "sta",
            0.072,
            1.725,
        ),
        (
            "{id: sea_resolution, name: Resolution, model: quantization_uniform, lsb: 0.3 arcsec}",
            "sea_resolution",
            "sea",
            0.0866,
            0.6033,
        ),
        (
            "{id: sea_resolution, name: Resolution, model: quantization_uniform, "
            "lsb: 0.309 arcsec}",
            "sea_resolution",
            "sea",
            0.0892,
            0.6037,
        ),
        (
            "{id: gra_pulse_weight, name: Pulse, model: quantization_uniform, lsb: 0.1 arcsec}",
            "gra_pulse_weight",
            "gra",
            0.0289,
            1.237,
        ),
        (
            "{id: sea_a_phi, name: A-phi, model: phase_error, phase: 0.03 deg, speed: 256, "
            "divisor: 3}",
            "sea_a_phi",
            "sea",
            0.141,
            0.6048,
        ),
        (
            "{id: sea_a_phi, name: A-phi, model: phase_error, phase: 0.025 deg, divisor: 3}",
            "sea_a_phi",
            "sea",
            0.117,
            0.5998,
        ),
        (
            "{id: sea_gain_unbalance, name: Gain, model: gain_imbalance, ratio: 3.65e-4, "
            "speed: 256}",
            "sea_gain_unbalance",
            "sea",
            0.147,
            0.6063,
        ),
        (
            """{id: sea_gain_unbalance, name: Gain, model: gain_imbalance, ratio: 3.65e-4,
         divisor: sqrt(2)}""",
            "sea_gain_unbalance",
            "sea",
            0.104,
            0.5973,
        ),
    ],
)
def test_variant_leaves(tmp_path, node, node_id, group, value, group_value):
    """report-reading.md Sec. 7.6 variant leaves: each changes only its own row."""
    r = variant(tmp_path, f"replace:\n  - {' '.join(node.split())}\n")
    assert sig(r, node_id) == pytest.approx(value, abs=1e-3)
    assert sig(r, group) == pytest.approx(group_value, abs=5e-4)


def test_linear_combination(tmp_path):
    r = variant(
        tmp_path,
        "replace:\n  - {id: sgu_alignment, name: SGU Alignment, combine: "
        "linear, children: [{id: a, name: a, sigma: 0.5}, "
        "{id: b, name: b, sigma: 0.5}]}\n",
    )
    assert sig(r, "sgu_alignment") == pytest.approx(1.0)
    assert r.bias_linear_total_rad is None  # the mixed rule needs an all-RSS tree


def test_error_types_partition_the_variance(baseline):
    """Every baseline leaf is typed (children inherit a group's type); the types' variances
    add up to the total's, and the mixed rule adds the bias RSS linearly to the rest."""
    r = roll(baseline)
    assert all(n.error_type for n in r.leaves())
    by_type = {k: v * ARCSEC_PER_RAD for k, v in r.by_error_type().items()}
    assert set(by_type) == {"bias", "random", "drift", "periodic"}
    total = r.total.sigma_rad * ARCSEC_PER_RAD
    assert math.fsum(s**2 for s in by_type.values()) == pytest.approx(total**2)
    bias = math.sqrt(math.fsum(sig(r, n.id) ** 2 for n in r.leaves() if n.error_type == "bias"))
    rest = math.sqrt(math.fsum(sig(r, n.id) ** 2 for n in r.leaves() if n.error_type != "bias"))
    assert r.bias_linear_total_rad * ARCSEC_PER_RAD == pytest.approx(bias + rest)
    # < 3.6: still met
    assert r.bias_linear_total_rad * ARCSEC_PER_RAD == pytest.approx(3.201, abs=1e-3)


def test_a_group_type_is_inherited(tmp_path):
    r = variant(
        tmp_path,
        "replace:\n  - {id: sgu_alignment, name: SGU Alignment, type: drift, "
        "children: [{id: a, name: a, sigma: 0.5}, "
        "{id: b, name: b, sigma: 0.5, type: bias}]}\n",
    )
    assert r.node("a").error_type == "drift" and r.node("b").error_type == "bias"


def test_elasticity_matches_the_closed_form(baseline):
    """sigma^2 = C + k T^2 for the linear gyro rows, so d ln sigma/d ln T = k T^2 / sigma^2."""
    from pads_models.kinds.budget import library_budget, parameter_elasticities

    r = roll(baseline)
    k_T2 = sum(
        sig(r, i) ** 2
        for i in ("gra_bias", "gra_random_drift", "gra_scale_factor", "gra_ia_alignment")
    )
    e = parameter_elasticities(baseline, library_budget(baseline))
    total = r.total.sigma_rad * ARCSEC_PER_RAD
    assert e["update_interval"].elasticity == pytest.approx(k_T2 / total**2, rel=1e-6)
    assert e["limit_cycle_rate"].elasticity == pytest.approx(0.067, abs=5e-4)


def test_sweep_locates_the_allocation_crossings(baseline):
    """GRA exceeds 2.0 arcsec past T = 484 s (8.1 min); the total exceeds 3.6 past 731 s."""
    from pads_models.kinds.budget import library_budget, run_sweep

    s = run_sweep(library_budget(baseline), "update_interval=60 s:1200 s:20", False)
    crossings = {c.node_id: c.at for c in s.crossings}
    assert set(crossings) == {"gra", "total"}
    assert crossings["gra"] == pytest.approx(484.4, abs=0.5)
    assert crossings["total"] == pytest.approx(731.3, abs=0.5)


def test_the_tree_figure_says_what_its_colours_are():
    """Groups, sources and nodes over their allocation have colours of their own, and the
    legend names each colour drawn and the allocation ticks."""
    result = pads.run(pads.load_study(BASELINE, {"update_interval": "10 min"}))
    ax = result.figures()["budget_tree.png"].axes[0]
    legend = ax.get_legend()
    assert [t.get_text() for t in legend.get_texts()] == [
        "group (its children combined)",
        "source (a leaf)",
        "over its allocation",
        "allocation (the requirement for the total)",
    ]
    drawn = {mcolors.to_hex(bar.get_facecolor()) for bar in ax.patches}
    assert drawn == {mcolors.to_hex(colour) for colour, _ in TREE_COLOURS.values()}
    calm = pads.run(pads.load_study(BASELINE)).figures()["budget_tree.png"].axes[0]
    assert "over its allocation" not in [t.get_text() for t in calm.get_legend().get_texts()]
