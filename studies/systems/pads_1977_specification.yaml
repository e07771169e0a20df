# The PADS hardware at the specifications of the error budget (Tables 3-1 to 3-4) where they
# differ from the simulated hardware of Table 3-6 (pads_1977.yaml, its base): the budget's
# built-in studies read their hardware from here.  The star tracker's error sources are
# `derived`: the simulation and the covariance analysis of this system take them from the
# hardware models that derive the budget's leaves (docs/budget.md), so `pads compare` of a
# budget and a covariance run of this system compares one hardware description.
schema: pads-system/1
base: pads_1977.yaml
title: PADS at the budget's specifications (Tables 3-1 to 3-4)

gyro:
  scale_factor: 100 ppm           # Table 3-4 scale factor stability (Table 3-6: 0)
  misalignment: 10 arcsec         # Table 3-4 IA alignment stability (Table 3-6: 0)

tracker:
  sensor_bias: derived            # RSS of the SSU's electronic bias and thermo-mechanical rows (Table 3-6: 1.4)
  sensor_noise: derived           # the SSU's NEA at +3.5 Mv (Table 3-2: 1.2; Table 3-6: 1.3)
  runout: derived                 # the SGU's runout row, as each gimbal's amplitude (Table 3-6: 0.35)
  perpendicularity: derived       # the SGU's perpendicularity row (Table 3-6: 0.5)
  inductosyn:
    one_speed: derived            # the 1-speed row (Table 3-6: 0.7)
    speed_256: derived            # RSS of the 256 theta rows (Table 3-6: 0.64)
    speed_512: derived            # RSS of the 512 theta rows (Table 3-6: 0.48)
    harmonics_are: sigma          # the budget's rows are 1-sigma values
