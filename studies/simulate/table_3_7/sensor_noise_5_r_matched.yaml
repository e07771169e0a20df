# Table 3-7 case: star sensor noise 5 arcsec, measurement covariance 5 arcsec
schema: pads-simulation/1
base: ../geo_baseline.yaml
title: "Table 3-7: star sensor noise 5 arcsec, measurement covariance 5 arcsec"
tracker: {sensor_noise: 5 arcsec}
filter: {r: 5 arcsec}
