# Table 3-7 case: gyro scale factor 100 ppm (constant)
schema: pads-simulation/1
base: ../geo_baseline.yaml
title: "Table 3-7: gyro scale factor 100 ppm (constant)"
gyro: {scale_factor: 100 ppm}
