# The baseline budget as the report prints it (--as-reported): every node with a printed
# sigma contributes it.  For pads regress.
schema: pads-budget/1
base: pads_baseline.yaml
title: PADS error summary, as reported

expectations:
  options: {as_reported: true}
  metrics:
    - {path: total.sigma_arcsec, value: 2.33, tolerance: 5.0e-3, source: "Table 3-1 Total RSS"}
    - {path: gra.sigma_arcsec, value: 1.25, tolerance: 5.0e-3, source: "Table 3-1"}
    - {path: sta.sigma_arcsec, value: 1.73, tolerance: 5.0e-3, source: "Table 3-1"}
    - {path: gra_ia_alignment.sigma_arcsec, value: 0.27, tolerance: 5.0e-3, source: "Table 3-4"}
