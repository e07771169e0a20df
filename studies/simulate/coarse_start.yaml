# The Table 3-6 baseline (geo_baseline.yaml) started from a coarse attitude: 1 deg per axis
# (the filter told so, P0 = 1 deg), ten times the report's 0.057-0.062 deg, for which "star
# acquisition will occur without a search procedure" (Sec. 2.1).  With 3 sigma of the
# predicted star position (3 deg) beyond the 0.25 deg half-field, the first acquisitions run
# the gimbal search pattern (tracker.search.gimbal_search: auto): a raster in each 0.5 deg
# field of a square spiral out to 3 sigma, nearest first, the first detection locked.  The
# pattern to 3 deg holds 225 fields, 217 s of rasters and slews at 4 deg/s, so Level 2
# selects 4 min before each update (the baseline's 30 s covers 30 fields, 0.9 deg, and most
# runs would miss their first stars).  The first residuals, up to ~1.4 deg, are re-linearised
# (filter.iterate_above) so that the covariance holds the estimate's error and the residual
# test does not reject the stars that follow.
schema: pads-simulation/1
title: PADS baseline, geosynchronous, coarse start (1 deg per axis, gimbal search)
base: geo_baseline.yaml

vehicle:
  initial_attitude_error: [1 deg, 1 deg, 1 deg]

tracker:
  selection_lead: 4 min           # the whole 3-sigma pattern fits before the first update

filter:
  p0_attitude: 1 deg              # told of the coarse start

# pads regress (20 runs): convergence within Sec. 2.2's requirement and the "initial
# acquisition and convergence" of 30 to 60 min, and the accepted values of this code
expectations:
  set: [run.runs=20]
  metrics:
    - {path: failed, at_most: 0, source: "every run converges"}
    - {path: metrics.runs_reaching_threshold, at_least: 20, source: "every run reaches 10 arcsec"}
    - {path: metrics.time_to_threshold_s, at_most: 3600, source: "C13 and Sec. 2.2: initial acquisition and convergence in 30 to 60 min"}
    - {path: metrics.steady_state_rss_arcsec, at_most: 6.24, source: "Sec. 2.2: 0.001 deg per axis (6.24 arcsec RSS of 3 axes)"}
    - {path: acquisition.gimbal_searches, at_least: 20, source: "the first acquisition of every run searches"}
    - {path: acquisition.missed, at_most: 0, source: "the 3-sigma pattern fits before the update"}
    - {path: metrics.steady_state_rss_arcsec, baseline: true, rel_tolerance: 0.01}
    - {path: metrics.time_to_threshold_s, baseline: true, rel_tolerance: 0.01}
    - {path: acquisition.acquisition_time_max_s, baseline: true, rel_tolerance: 0.01}
