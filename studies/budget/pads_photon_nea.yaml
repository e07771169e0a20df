# The baseline budget with the NEA row as the `nea_photon` budget model of a chosen star's
# magnitude, of the system's photometry ($system.star_sensor.photometry): at the +3.5 Mv of the
# SSU's sensitivity it is the baseline's derived row, 1.24 arcsec (the specification is 1.2).
# `pads budget builtin:budget/pads_photon_nea --set star_magnitude=2.5` gives the NEA of a
# brighter star (0.78 arcsec); --sweep star_magnitude=1:5:9 shows how fast it grows.
schema: pads-budget/1
base: pads_baseline.yaml
title: PADS error summary, photon-noise NEA of a chosen star (Sec. 4.1.1)

parameters:
  star_magnitude: 3.5          # instrument magnitude (S-20, A0 reference) of the tracked star

replace:
  - id: ssu_nea
    name: SSU Noise Equivalent Angle (photon noise)
    model: nea_photon
    magnitude: $star_magnitude
    ifov: $system.star_sensor.photometry.ifov
    ref_magnitude: $system.star_sensor.photometry.ref_magnitude
    ref_irradiance: $system.star_sensor.photometry.ref_irradiance
    aperture: $system.star_sensor.photometry.aperture
    responsivity: $system.star_sensor.photometry.responsivity
    transmission: $system.star_sensor.photometry.transmission
    sample_time: $system.star_sensor.photometry.sample_time
    scan_frequency: $system.star_sensor.photometry.scan_frequency
    bandwidth: $system.star_sensor.photometry.bandwidth
    background_e_per_s: $system.star_sensor.photometry.background_e_per_s
    excess_noise_factor: $system.star_sensor.photometry.excess_noise_factor
    type: random
    reported: {sigma: 1.24}      # Sec. 4.1.1 "NEA = 1.24 arc seconds"
    source: Sec. 4.1.1 photometry

known_differences:             # the baseline's, but the row's printed value is Sec. 4.1.1's
  ssu_nea: null

expectations:
  metrics:
    - {path: ssu_nea.sigma_arcsec, value: 1.24, tolerance: 5.0e-3, source: "Sec. 4.1.1 NEA = 1.24"}
    - {path: sta.sigma_arcsec, value: 1.7669, tolerance: 5.0e-4, source: "the baseline's: the budget model and the hardware model of the NEA agree"}
    - {path: total.sigma_arcsec, value: 2.2100, tolerance: 5.0e-4, source: "the baseline's"}
