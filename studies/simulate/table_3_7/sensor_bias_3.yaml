# Table 3-7 case: star sensor bias 3 arcsec (about twice nominal)
schema: pads-simulation/1
base: ../geo_baseline.yaml
title: "Table 3-7: star sensor bias 3 arcsec (about twice nominal)"
tracker: {sensor_bias: 3 arcsec}
