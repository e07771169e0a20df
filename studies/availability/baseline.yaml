# Star availability, the built-in baseline of `pads availability` (report Sec. 3.2).
#
# Every key is written out with its default: the report's value where the report gives one
# (magnitude limit, sun shade, structure clearance, separation) and a marked assumption [L]
# where it does not; the tracker (gimbal stops, mount) is the system's.  Run `pads availability` for this study; the options
# --orbit, --catalog, --start, --duration, --step, ... override it.
schema: pads-availability/1
title: Star availability, earth-pointing vehicle
system: builtin:systems/pads_1977   # the tracker's gimbal stops and mount (its tracker section)
description: >
  Geosynchronous equatorial orbit, earth-pointing (local vertical / local horizontal)
  vehicle, tracker boresight along the orbit normal (north) at zero gimbal angles,
  Hipparcos bright stars selected on the S-20 instrument magnitude.

orbit:
  type: geo                  # geo | leo-sso | equatorial | kepler | tle
  longitude: 0 deg           # [L] the report gives none; it only shifts the sidereal phase

span:
  start: null                   # [L] J2000.0 (2000-01-01T12:00:00Z; the report gives no date,
                                #   and the date sets the Sun), or a TLE's own epoch
  duration: 1 day
  step: 60 s

catalog:
  source: bright             # bright | table-3-5 | a pads-catalog/1 CSV file
  magnitude: instrument      # instrument (S-20, A0-referenced) | V
  mag_limit: 3.5             # Sec. 2.2: "+3.5 Mv A0 and brighter"
  color_coefficient: 0.57    # m_inst = V + 0.57 (B-V) + offset, fitted to Table 3-5
  instrument_offset: 0 mag

sky:                         # stars that can share the search field: wrong-star lock, Sec. 2.3.1
  source: bright             # bright | table-3-5 | a pads-catalog/1 CSV file | none (no test)
  mag_limit: 6.0 mag         # [L] instrument magnitude (catalog.color_coefficient); one 0.3 mag
                             #   fainter than a +3.5 target wins < 1 search in 10^7

exclusions:
  sun: 45 deg                # Sec. 2.1: the sun shade permits tracking to 45 deg of the Sun
  moon: 15 deg               # [L] the report has no Moon rule
  earth_limb_height: 100 km  # [L] line of sight must clear the limb by this tangent height
  structure_margin: 15 deg   # Sec. 2.1: tracking to within 15 deg of the structure
  structure:                 # keep-out cones fixed to the tracker base (tracker axes)
    - name: spacecraft body behind the mounting plane
      direction: [0, -1, 0]
      radius: 90 deg

requirement:
  separation: 15 deg         # Sec. 2.2: three or more stars mutually separated by > 15 deg

selection:                   # --select-catalog
  max_stars: 50              # Sec. 5.2.1: a master catalogue of up to 50 stars
  target_available: 6        # [L] then add stars while they raise N toward Table 3-5's minimum
  max_wrong_lock: 0.01       # [L] leave out stars whose mean chance of a wrong-star lock over
                             #   their available epochs is over this fraction
