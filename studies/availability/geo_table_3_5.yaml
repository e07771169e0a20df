# Figure 3-1 reconstructed: the report's Section 3.2 set-up with the Table 3-5 catalogue.
#
# Figure 3-1 is a geometric availability ("boresight nominally directed north, m_v = 3.5,
# FOV +/-15 x +/-45 deg"): its caption names no Sun or Moon rule, so both are off here.  The
# Table 3-5 positions are mean places of about 1966.0, so the span starts then and the
# geostationary orbit lies in the equator the table was computed for; one sidereal day
# covers every geometry once.  Result: N from 6 to 12, mean 9.10, three stars mutually
# > 15 deg apart 100 % of the time (docs/availability.md compares it with report-reading.md Sec. 6.2).
schema: pads-availability/1
base: baseline.yaml
title: Figure 3-1, star availability in geosynchronous orbit (Table 3-5 catalogue)

span:
  start: 1966-01-01T00:00:00Z
  duration: 86164.0905 s     # one sidereal day
  step: 60 s

catalog:
  source: table-3-5          # mag_inst as printed: the instrument magnitude

exclusions:
  sun: 0 deg
  moon: 0 deg

# pads regress: the Figure 3-1 reconstruction of report-reading.md Sec. 6.2 (a 60 s grid puts each
# of the 48 daily field crossings to within a step, hence 0.01 on each P(N))
expectations:
  metrics:
    - {path: min_available, value: 6, tolerance: 0, source: "report-reading.md Sec. 6.2: N from 6"}
    - {path: max_available, value: 12, tolerance: 0, source: "report-reading.md Sec. 6.2: to 12"}
    - {path: mean_available, value: 9.1, tolerance: 0.05, source: "report-reading.md Sec. 6.2: mean 9.1"}
    - {path: fraction_ge3_separated, value: 1.0, tolerance: 0, source: "Sec. 2.2 requirement met 100 %"}
    - {path: histogram.6, value: 0.184, tolerance: 0.01, source: "report-reading.md Sec. 6.2"}
    - {path: histogram.9, value: 0.175, tolerance: 0.01, source: "report-reading.md Sec. 6.2"}
    - {path: histogram.11, value: 0.292, tolerance: 0.01, source: "report-reading.md Sec. 6.2"}
