# Table 3-7 case: filter update period 10 min
schema: pads-simulation/1
base: ../geo_baseline.yaml
title: "Table 3-7: filter update period 10 min"
parameters: {update_interval: 10 min}
