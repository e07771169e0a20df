# Table 3-7 case: gyro noise 0.1 deg/hr (1 s smoothing), state noise covariance unchanged
schema: pads-simulation/1
base: ../geo_baseline.yaml
title: "Table 3-7: gyro noise 0.1 deg/hr (1 s smoothing), state noise covariance unchanged"
gyro: {noise: 0.1 deg/hr}
