# An orbit from a two-line element set, propagated with SGP4: the ISS element set of
# Vallado's SGP4 verification (epoch 2008-09-20), for six hours from its epoch.  With the
# report's mount the boresight follows the orbit normal of a 51.6 deg orbit; every key not
# written here has its baseline.yaml default.
schema: pads-availability/1
title: Star availability on the ISS orbit (TLE of 2008-09-20, SGP4)
system: builtin:systems/pads_1977   # the tracker's gimbal stops and mount

orbit:
  type: tle
  file: iss_2008.tle

span:
  start: 2008-09-20T12:25:40Z
  duration: 6 hr
  step: 10 s
