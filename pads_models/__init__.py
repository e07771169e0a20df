"""pads_models: the PADS library (NASA/TRW Precision Attitude Determination System report)
and its public API.

    import pads_models as pads
    study = pads.load_study("builtin:budget/pads_baseline", overrides={"update_interval": "10 min"})
    result = pads.run(study)          # any kind; a typed result
    result.to_dict(), result.tables(), result.figure(), print(result.text())
    db = pads.open_database("pads-results"); db.runs(); db.run(run_id).tables()
    env = pads.environment(config); pads.simulation(config, env, runs=10)   # no study file

Models and analyses are functions of arrays and typed parameters, SI units inside
(``ground``, ``hardware``, ``flight``, ``analyses``); ``kinds`` turns a study into a result;
``study`` reads study files; ``db`` is the study database.  See docs/api.md.
"""

__version__ = "0.1.0"
DISTRIBUTION = "pads-attitude"  # the name to install (``pip install pads-attitude``);
# on PyPI ``pads`` is an unrelated package

_API = {"load_study", "override", "run", "open_database", "with_sections"}
_OTHER = {
    "PadsError": "pads_models.errors",
    "StudyError": "pads_models.errors",
    "Study": "pads_models.study.loader",
    "Result": "pads_models.results",
    "KINDS": "pads_models.kinds",
    "builtin_names": "pads_models.study.builtin",
    "builtin_studies": "pads_models.study.builtin",
    "builtin_text": "pads_models.study.builtin",
    "copy_builtin": "pads_models.study.builtin",
    "environment": "pads_models.model",
    "simulation": "pads_models.model",
    "covariance": "pads_models.model",
    "simulation_setup": "pads_models.model",
    "error_sources": "pads_models.model",
    "SimulationSetup": "pads_models.model",
    "SimulationConfig": "pads_models.analyses.simulation",
    "GyroConfig": "pads_models.analyses.simulation",
    "TrackerConfig": "pads_models.analyses.simulation",
    "FilterConfig": "pads_models.analyses.simulation",
    "FlightComputerConfig": "pads_models.analyses.simulation",
    "Environment": "pads_models.analyses.simulation",
    "BatchResult": "pads_models.analyses.simulation",
    "CovarianceAnalysis": "pads_models.analyses.covariance",
}


def __getattr__(name: str):
    """The API, imported on first use (``import pads_models`` stays light)."""
    import importlib

    if name in _API:
        return getattr(importlib.import_module("pads_models.api"), name)
    if name in _OTHER:
        return getattr(importlib.import_module(_OTHER[name]), name)
    raise AttributeError(f"module 'pads_models' has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + list(_API) + list(_OTHER))


__all__ = sorted(_API | set(_OTHER) | {"__version__", "DISTRIBUTION"})
