# The baseline budget with the NEA computed by the Sec. 4.1.1 photon-noise chain instead of
# the 1.2 arcsec specification value: 1.24 arcsec at +3.5 Mv (STA 1.76, total 2.29; 2.34
# with the report's 0.5 Computation row).
# `pads budget studies/budget/pads_photon_nea.yaml --set star_magnitude=2.5` gives the NEA of
# a brighter star (0.78 arcsec); --sweep star_magnitude=1:5:9 shows how fast it grows.
schema: pads-budget/1
base: pads_baseline.yaml
title: PADS error summary, photon-noise NEA (Sec. 4.1.1)

parameters:
  star_magnitude: 3.5          # instrument magnitude (S-20, A0 reference) of the tracked star

replace:
  - id: ssu_nea
    name: SSU Noise Equivalent Angle (photon noise)
    model: nea_photon
    magnitude: $star_magnitude
    ifov: 88.6 arcsec            # Sec. 4.1.1 (Sec. 2 quotes 84 arcsec: report-reading.md D7)
    aperture: 54 cm^2
    responsivity: 0.072 A/W
    transmission: 0.7
    sample_time: 1/1200 s        # per axis sample
    scan_frequency: 300 Hz
    bandwidth: 25 Hz
    type: random
    reported: {sigma: 1.24}      # Sec. 4.1.1 "NEA = 1.24 arc seconds"
    source: Sec. 4.1.1 photometry

known_differences:             # the baseline's, and the Star Tracker the NEA moves
  sta: Table 3-2's 1.73 carries the NEA at its 1.2 specification; the Sec. 4.1.1 photon-noise NEA (1.24) gives 1.76
  total: the printed 2.33 adds the GRA rounded up to 1.25 and the 0.5 Computation allowance; with the photon-noise NEA (and the SSU A/D) the rows give 2.29 (2.34 with 0.5, without the A/D)

expectations:
  metrics:
    - {path: ssu_nea.sigma_arcsec, value: 1.24, tolerance: 5.0e-3, source: "Sec. 4.1.1 NEA = 1.24"}
    - {path: sta.sigma_arcsec, value: 1.758, tolerance: 1.0e-3, source: "report-reading.md Sec. 7.6"}
    - {path: total.sigma_arcsec, value: 2.2937, tolerance: 1.0e-3, source: "report-reading.md Sec. 7.6 gives 2.344 with Computation at 0.5; modelled here (0.048), with the baseline's SSU A/D leaf (0.127; 2.2902 without it)"}
