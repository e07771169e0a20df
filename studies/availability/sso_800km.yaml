# A low sun-synchronous orbit from the report's envelope (Sec. 2.2: 200 to 2500 nmi,
# sun-synchronous): 800 km (432 nmi), inclination 98.60 deg from J2, ascending node at
# 10:30 local time.  Same earth-pointing vehicle and tracker mount as in GEO (boresight
# along the orbit normal); every key not written here has its baseline.yaml default.
# The Earth's disk, 62.7 deg in radius from 800 km, cuts into the nadir side of the outer
# gimbal's +/-45 deg.
schema: pads-availability/1
title: Star availability in an 800 km sun-synchronous orbit (10:30 ascending node)
system: builtin:systems/pads_1977   # the tracker's gimbal stops and mount

orbit:
  type: leo-sso
  altitude: 800 km
  ltan: 10.5 hr
  arg_latitude: 0 deg

span:
  start: 2026-03-20T00:00:00Z
  duration: 1 day
  step: 10 s
