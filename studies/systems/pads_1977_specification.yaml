# The PADS hardware at the specifications of the error budget (Tables 3-1 to 3-4) where they
# differ from the simulated hardware of Table 3-6 (pads_1977.yaml, its base): the budget's
# built-in studies read their hardware from here.
schema: pads-system/1
base: pads_1977.yaml
title: PADS at the budget's specifications (Tables 3-1 to 3-4)

gyro:
  scale_factor: 100 ppm           # Table 3-4 scale factor stability (Table 3-6: 0)
  misalignment: 10 arcsec         # Table 3-4 IA alignment stability (Table 3-6: 0)

tracker:
  sensor_bias: 0.48 arcsec        # Table 3-2 SSU bias stability, RSS of 0.14 and 0.46 (Table 3-6: 1.4)
  sensor_noise: 1.2 arcsec        # Table 3-2 SSU noise equivalent angle (Table 3-6: 1.3)
  runout: 0.5 arcsec              # Table 3-2 SGU runout (Table 3-6: 0.35 each axis)
  inductosyn:
    speed_256: 0.5 arcsec         # Table 3-2 256 theta (Table 3-6: 0.64)
    harmonics_are: sigma          # Table 3-2 gives 1-sigma values
