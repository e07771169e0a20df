# All of Table 3-7 in one file: the baseline and each parameter variation as a case of one
# sweep (each case is its own run; re-running skips the cases already complete).
# The single-case files in table_3_7/ are the same cases one at a time.  The two cases whose
# filter is far from the truth turn the residual test off, as the report's filter had none.
schema: pads-simulation/1
base: geo_baseline.yaml
title: "Table 3-7: simulated parameter variation cases"

sweep:
  id: table_3_7
  cases:
    - {name: baseline}
    - {name: sensor_noise_5_r_matched, set: {tracker.sensor_noise: 5 arcsec, filter.r: 5 arcsec}}
    - {name: sensor_noise_5_r_nominal, set: {tracker.sensor_noise: 5 arcsec,
                                             filter.residual_gate: none}}
    - {name: sensor_bias_3, set: {tracker.sensor_bias: 3 arcsec}}
    - {name: orthogonality_2, set: {tracker.perpendicularity: 2 arcsec}}
    - {name: orthogonality_5, set: {tracker.perpendicularity: 5 arcsec}}
    - {name: gyro_noise_0_05, set: {gyro.noise: 0.05 deg/hr}}
    - {name: gyro_noise_0_1, set: {gyro.noise: 0.1 deg/hr}}
    - {name: gyro_noise_0_2, set: {gyro.noise: 0.2 deg/hr, filter.residual_gate: none}}
    - {name: gyro_misalignment_10, set: {gyro.misalignment: 10 arcsec}}
    - {name: gyro_misalignment_100, set: {gyro.misalignment: 100 arcsec}}
    - {name: scale_factor_100, set: {gyro.scale_factor: 100 ppm}}
    - {name: scale_factor_1000, set: {gyro.scale_factor: 1000 ppm}}
    - {name: update_2min, set: {update_interval: 2 min}}
    - {name: update_10min, set: {update_interval: 10 min}}
