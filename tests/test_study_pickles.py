"""A validated study pickles (a sweep's case goes to its worker so): it is validated again
where it is unpickled, and comes back equal, sections, sweep and system source included."""

import pickle

import pytest

import pads_models as pads
from pads_models.study.builtin import builtin_studies

NAMES = [s.name for s in builtin_studies()]


@pytest.mark.parametrize("name", NAMES)
def test_every_builtin_study_pickles_to_an_equal_study(name):
    study = pads.load_study(f"builtin:{name}")
    back = pickle.loads(pickle.dumps(study))
    assert back == study and back.model == study.model and back.sha256 == study.sha256
    for field in ("lines", "merged", "typed_overrides", "references", "sections"):
        assert getattr(back, field) == getattr(study, field), field
    assert (back.sweep, back.expectations) == (study.sweep, study.expectations)
    assert (back.system_source, back.system_replaced) == (study.system_source, False)


def test_a_sweep_case_and_a_replaced_system_pickle_with_their_overrides():
    study = pads.load_study("builtin:simulate/table_3_7_sweep", system="builtin:systems/pads_1977")
    case = study.sweep.cases[1].study
    back = pickle.loads(pickle.dumps(case))
    assert back == case and back.overrides == case.overrides != ()
    assert back.typed_overrides == case.typed_overrides
    assert back.system_replaced and back.system_source == case.system_source
    assert back.model.simulation_config() == case.model.simulation_config()
