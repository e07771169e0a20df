# Table 3-7 case: gimbal orthogonality 2 arcsec
schema: pads-simulation/1
base: ../geo_baseline.yaml
title: "Table 3-7: gimbal orthogonality 2 arcsec"
tracker: {perpendicularity: 2 arcsec}
