# Table 3-1 as the report adds it: the baseline budget with the Computation row at the
# report's 0.5 arcsec (Sec. 2.3.6: "software accuracy better than 0.5 arcsec"), an allowance
# rather than an analysis.  pads_baseline.yaml derives the row from the DPA's arithmetic and
# algorithm (model: computation, 0.048 arcsec); this study keeps the report's arithmetic of
# Table 3-1 checked: its total 2.3225 (printed 2.33, from GRA rounded to 1.25).  The report's
# Table 3-3 has no row for the SSU A/D (the baseline's sea_ssu_adc leaf, 0.127 arcsec): as
# printed, the leaf carries nothing here.
schema: pads-budget/1
base: pads_baseline.yaml
title: PADS error summary, Table 3-1 (Computation at the report's 0.5 arcsec)

replace:
  - id: computation
    name: Computation
    source: Table 3-1; Sec. 2.3.6 software accuracy better than 0.5 arcsec
    allocation: 1.0
    sigma: 0.5
    type: random
    reported: {sigma: 0.5, var: 0.25}
  - id: sea_ssu_adc
    name: SSU A/D Quantization
    sigma: 0
    type: random
    source: Sec. 2.3.2, 4.2
    note: not in the report's Table 3-3; the baseline's 0.127 arcsec (pads_baseline.yaml)

known_differences:             # the baseline's, but the Computation row agrees at 0.5, the SEA without the A/D
  computation: null
  sea: null

# pads regress: the report's numbers (report-reading.md Sec. 7.2 to 7.5; tolerance half a unit in
# the last digit of the four-decimal vectors of report-reading.md Sec. 7.6)
expectations:
  metrics:
    - {path: sta.sigma_arcsec, value: 1.7295, tolerance: 5.0e-4, source: "Table 3-2 total 1.73"}
    - {path: sea.sigma_arcsec, value: 0.6024, tolerance: 5.0e-4, source: "Table 3-3 total 0.6"}
    - {path: gra.sigma_arcsec, value: 1.2410, tolerance: 5.0e-4, source: "Table 3-4 total 1.24"}
    - {path: rba.sigma_arcsec, value: 0.5, tolerance: 5.0e-4, source: "Table 3-1"}
    - {path: computation.sigma_arcsec, value: 0.5, tolerance: 5.0e-4, source: "Table 3-1"}
    - {path: total.sigma_arcsec, value: 2.3225, tolerance: 5.0e-4, source: "Table 3-1 (prints 2.33 from GRA 1.25)"}
    - {path: total.allocations_rss_arcsec, value: 3.5721, tolerance: 5.0e-4, source: "Table 3-1 prints 3.6"}
    - {path: requirement_arcsec, value: 3.6, tolerance: 1.0e-9, source: "0.001 deg"}
