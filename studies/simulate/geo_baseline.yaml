# PADS closed-loop simulation, the nominal case of Sec. 3.2 (Table 3-6): geosynchronous
# equatorial orbit, tracker boresight north at zero gimbal angles, Table 3-5 stars as both
# truth and on-board catalogue, first sighting at 5 min and one every 5 min, 2 hours.
# Every value below is the library default, written out so the file documents the set-up.
# The readings the report leaves open ([L], docs/report-reading.md Sec. 0.2) are marked "assumption".
schema: pads-simulation/1
title: PADS baseline, geosynchronous (Table 3-6)

parameters:
  update_interval: 5 min          # Sec. 3.2: first sighting at 5 min, then every 5 min

run:
  duration: 2 hr
  runs: 20
  seed: 1
  chunk_runs: 50                  # fixed blocks of runs: same bits for any --workers
  level1_period: 0.2 s            # Sec. 2.3.6 Level 1 (gyro processing, attitude, STM)
  update_interval: $update_interval
  decimation: 10 s                # time-series sampling for the plots and the MCAP file
  timeseries_runs: 5              # runs written to timeseries.mcap
  signs: random                   # assumption: signs of the Table 3-6 constant errors

environment:
  orbit: {type: geo, longitude: 0 deg}
  start: 2000-03-20T00:00:00Z     # assumption: the report gives no date (sets the Sun, aberration)
  catalog: {source: table-3-5, magnitude: instrument, mag_limit: 3.5}
  sky: {source: bright, magnitude: instrument, mag_limit: 6.0}   # assumption: the truth sky searched
  exclusions: {sun: 45 deg, moon: 15 deg, earth_limb_height: 100 km, structure_margin: 15 deg}
  aberration: earth_and_orbit     # Sec. 5.2.2 aberration correction (truth and flight software)

vehicle:
  limit_cycle_rate: 0.005 deg/s   # Table 3-4 note (1)
  limit_cycle_amplitude: 0.1 deg  # assumption: dead band of the limit cycle
  initial_attitude_error: [0.057 deg, 0.059 deg, 0.062 deg]   # Table 3-6 (roll, pitch, yaw)

gyro:
  pulse_weight: 0.1 arcsec        # Sec. 2.3.3.2
  noise: 0.02 deg/hr              # Table 3-6, white rate noise with 1 s smoothing
  smoothing: 1 s                  # (or arw: ... deg/sqrt(hr) instead of noise and smoothing)
  bias: 0.05 deg/hr               # Table 3-6 initial drift bias uncertainty (filter starts at 0)
  ramp: 0 deg/hr^2
  rate_random_walk: 0 deg/hr/sqrt(hr)   # bias instability, not in Table 3-6
  scale_factor: 0 ppm             # Table 3-6
  misalignment: 0 arcsec          # Table 3-6

tracker:
  outer_limit: 45 deg
  inner_limit: 15 deg
  boresight: [0, -1, 0]           # PADS axes: north in GEO (x east, y south, z nadir)
  outer_axis: [1, 0, 0]
  slew_rate: 4 deg/s              # Sec. 2.2: > 4 deg/s
  search:                         # SSU search mode (Sec. 2.3.1): acquisition = raster + settle
    field_half_width: 0.25 deg    # Sec. 2.3.1: 0.5 x 0.5 deg optical field
    raster_steps: 32              # Sec. 2.3.1: 32 x 32 step raster, terminated on the brightest star
    dwell: 1/1200 s               # assumption: one Sec. 4.1.1 sample per step (raster 0.853 s)
    settle: 0.5 s                 # assumption: tracking-loop pull-in after the raster
    threshold_magnitude: 4.5      # assumption: detection threshold, 1 mag below the +3.5 catalogue
    retries: 1                    # assumption: rasters again after a miss, if time allows
    gimbal_search: auto           # assumption: gimbal search pattern when 3 sigma > half-field (Sec. 2.1)
    pattern_overlap: 0.1          # assumption: overlap of the pattern's fields
    pattern_sigmas: 3             # assumption: the pattern covers 3 sigma of the filter's pointing
  selection_lead: 30 s            # assumption: Level 2 selects this long before the update
  selection_margin: 0.25 deg      # assumption: kept from the gimbal stops
  sensor_bias: 1.4 arcsec         # Table 3-6, each axis
  sensor_noise: 1.3 arcsec        # Table 3-6, each axis
  noise_model: fixed              # or photon: the Sec. 4.1.1 NEA of the tracked star
  perpendicularity: 0.5 arcsec    # Table 3-6
  runout: 0.35 arcsec             # Table 3-6, each axis
  inductosyn: {one_speed: 0.7 arcsec, speed_256: 0.64 arcsec, speed_512: 0.48 arcsec,
               harmonics_are: amplitude,    # assumption [L]: or sigma (amplitude sqrt(2) x)
               noise: 0.15 arcsec, encoder_bits: 22}
  track_error: 2 arcsec           # assumption: servo tracking error seen by the SSU, 1 sigma
  linear_range: 0.25 deg          # Sec. 2.3.1.2: SSU linear region (an offset beyond: no measurement)
  misalignment: [0 arcsec, 0 arcsec, 0 arcsec]

filter:
  q_attitude: 1.5e-12             # Table 3-6 "corresponds to gyro noise of 0.03 deg/hr"
  q_attitude_units: half_angle    # assumption [M]: Euler-parameter units, per 300 s (x4 in rad^2)
  q_bias: 1.0e-16                 # Table 3-6, (rad/s)^2 per 300 s (assumption [L])
  q_reference_interval: 5 min
  q_scale_with_interval: true     # assumption [M]: Q grows with the update interval
  r: 1 arcsec                     # Table 3-6 measurement noise covariance
  r_geometric: false              # the report's R in sine units on both rows
  p0_attitude: 0.114 deg          # Table 3-6 initial error covariance
  p0_bias: 0.05 deg/hr
  joseph: true
  nis_limit: 1.0e4                # an applied measurement this far out marks the run diverged
  residual_gate: 1.0e-6           # assumption: residual test, reject NIS > -2 ln(1e-6) = 27.6 (2 dof)
  iterate_above: 0.1 deg          # assumption: a larger residual is re-linearised (iterated update)
  reset_after: 3                  # assumption: P back to P0 after 3 rejections in a row (0: never)

flight:                           # the flight algorithms' arithmetic (Sec. 2.3.5, 5.0; docs/simulation.md)
  gyro_reference: {arithmetic: float64, renormalize_every: 1}   # or fixed (word_bits 8-64, rounding) / float32
  filter: {arithmetic: float64}   # or fixed (word_bits 8-53, rounding round|truncate) / float32;
                                  # the DPA's double precision on 16-bit words is fixed, 32 bits

metrics:
  threshold: 10 arcsec
  steady_state_window: 1 hr
  convergence_updates: 6
  cumulative: {power: 1, start: 0 s, form: mean}   # assumption: the report never defines it

# pads regress (20 runs, the CI size): the Sec. 3.2 claims, and the accepted values of this
# code (studies/baselines/) so that any change to the models shows
expectations:
  set: [run.runs=20]
  metrics:
    - {path: metrics.rss_after_update_arcsec.1, at_least: 5, at_most: 20, source: "C1: ~10 arcsec region after the sightings at 5 and 10 min (report-reading.md Sec. 6.6: 5-20)"}
    - {path: metrics.steady_state_rss_arcsec, at_most: 6.24, source: "Sec. 2.2: 0.001 deg per axis (6.24 arcsec RSS of 3 axes)"}
    - {path: metrics.time_to_threshold_s, at_most: 3600, source: "C13: steady state within 30 to 60 min"}
    - {path: metrics.final_bias_error_deg_per_hr, at_most: 0.0022, source: "Sec. 2.2: bias better than 0.002 deg/hr (+10 % for the sampling of 20 runs)"}
    - {path: acquisition.wrong_star_locks, at_most: 0, source: "no Table 3-5 star has a neighbour brighter than the +4.5 threshold within 0.6 deg (bright-star sky)"}
    - {path: acquisition.skipped_updates, at_most: 0, source: "every acquisition locks the target and the residual test passes it"}
    - {path: metrics.steady_state_rss_arcsec, baseline: true, rel_tolerance: 0.01}
    - {path: metrics.cumulative_measure_arcsec, baseline: true, rel_tolerance: 0.01}
    - {path: metrics.nees_mean, baseline: true, rel_tolerance: 0.01}
    - {path: metrics.final_bias_error_deg_per_hr, baseline: true, rel_tolerance: 0.01}
