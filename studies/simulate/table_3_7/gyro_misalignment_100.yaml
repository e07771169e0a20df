# Table 3-7 case: gyro misalignment 100 arcsec (constant)
schema: pads-simulation/1
base: ../geo_baseline.yaml
title: "Table 3-7: gyro misalignment 100 arcsec (constant)"
gyro: {misalignment: 100 arcsec}
