# ruff: noqa: E501 (each key is one JSON text of the inputs, as the code looks it up)
"""The Computation row of the built-in arithmetics (the DPA's 32-bit fixed point, rounded;
float32; float64) at the baseline's inputs (GEO limit cycle, no coning, Level 1 every 0.2 s,
RMS over 2 h, the 5-minute update and the two intervals of its elasticity), as
``analyses.computation._compute`` gives them: ``pads budget`` reads them instead of compiling
the fixed-point kernels.  The key is the JSON of every input of the row
(``computation._inputs``); the values are (roundoff_rad, commutation_limit_cycle_rad,
commutation_coning_rad).  tests/test_startup.py recomputes every entry with the kernels and
requires the same bits, so a change of the kernels that moves a row fails there and the table
is regenerated (the test prints the entries)."""

ROWS: dict[str, tuple[float, float, float]] = {
    '[["fixed", 32, "round", 1], 0.2, 300.0, 7200.0, [7.2921159e-05, 8.726646259971648e-05, 0.0017453292519943296], null]': (
        2.3179367867226722e-07,
        1.2419304437646164e-09,
        0.0,
    ),
    '[["fixed", 32, "round", 1], 0.2, 300.03, 7200.0, [7.2921159e-05, 8.726646259971648e-05, 0.0017453292519943296], null]': (
        2.3064034938564275e-07,
        1.2418172137809457e-09,
        0.0,
    ),
    '[["fixed", 32, "round", 1], 0.2, 299.97, 7200.0, [7.2921159e-05, 8.726646259971648e-05, 0.0017453292519943296], null]': (
        2.3200726429914273e-07,
        1.2418864098560332e-09,
        0.0,
    ),
    '[["float32", 32, "round", 1], 0.2, 300.0, 7200.0, [7.2921159e-05, 8.726646259971648e-05, 0.0017453292519943296], null]': (
        1.3274151353016795e-05,
        1.2419304437646164e-09,
        0.0,
    ),
    '[["float32", 32, "round", 1], 0.2, 300.03, 7200.0, [7.2921159e-05, 8.726646259971648e-05, 0.0017453292519943296], null]': (
        1.3299097972507903e-05,
        1.2418172137809457e-09,
        0.0,
    ),
    '[["float32", 32, "round", 1], 0.2, 299.97, 7200.0, [7.2921159e-05, 8.726646259971648e-05, 0.0017453292519943296], null]': (
        1.3271457157394933e-05,
        1.2418864098560332e-09,
        0.0,
    ),
    '[["float64", 64, "round", 1], 0.2, 300.0, 7200.0, [7.2921159e-05, 8.726646259971648e-05, 0.0017453292519943296], null]': (
        0.0,
        1.2419304437646164e-09,
        0.0,
    ),
    '[["float64", 64, "round", 1], 0.2, 300.03, 7200.0, [7.2921159e-05, 8.726646259971648e-05, 0.0017453292519943296], null]': (
        0.0,
        1.2418172137809457e-09,
        0.0,
    ),
    '[["float64", 64, "round", 1], 0.2, 299.97, 7200.0, [7.2921159e-05, 8.726646259971648e-05, 0.0017453292519943296], null]': (
        0.0,
        1.2418864098560332e-09,
        0.0,
    ),
}
