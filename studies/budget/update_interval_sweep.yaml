# The Table 3-1 budget over update intervals, one run per interval (compare with
# `pads budget --sweep update_interval=...`, which tabulates within one run).
schema: pads-budget/1
base: pads_baseline.yaml
title: PADS error summary against the update interval

sweep:
  grid:
    update_interval: [30 s, 2 min, 5 min, 8 min, 10 min, 12 min]
