# The Section 3.2 orbit over a year with the Hipparcos bright stars and every rule on: the
# Sun (45 deg sun shade) sweeps the northern field of regard from April to August.
# `pads availability studies/availability/geo_bright_year.yaml` (about 2 s).
schema: pads-availability/1
base: baseline.yaml
title: Star availability in geosynchronous orbit over a year (bright stars, all rules)

span:
  start: 2026-01-01T00:00:00Z
  duration: 365.25 day
  step: 60 s
