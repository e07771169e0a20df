"""The star tracker's field and mount (Sec. 2.3.1: the gimbal stops, the boresight and outer
gimbal axis in PADS axes) and the strapdown tracker (``hardware.strapdown``): the
``tracker`` section of a ``pads-availability/1`` study, on which a system's and a
``pads-simulation/1`` study's tracker build (``hardware.TrackerSpec``), kept apart from the
availability schema so that reading a system imports none of it."""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import BeforeValidator, Field, model_validator

from pads_models.flight.tracker_reference import INNER_LIMIT_RAD, OUTER_LIMIT_RAD
from pads_models.ground.tracker_geometry import tracker_mount
from pads_models.hardware.strapdown import StrapdownConfig
from pads_models.units import RAD_PER_DEG, UnitError, parse_quantity

from .common import Quantity, StrictModel


def ranged(
    kind: str, low: float, high: float, what: str, unit: str, factor: float, high_open: bool = False
):
    """A quantity of ``kind`` in [low, high] (or [low, high)), with a message in ``unit``."""

    def parse(value):
        try:
            si = parse_quantity(value, kind)
        except UnitError as exc:
            raise ValueError(str(exc)) from None
        if si < low or si > high or (high_open and si >= high):
            bracket = ")" if high_open else "]"
            raise ValueError(
                f"expected {what} in [{low / factor:g}, {high / factor:g}"
                f"{bracket} {unit}, got {value!r}"
            )
        return si

    return Annotated[float, BeforeValidator(parse)]


GimbalLimit = ranged("angle", 0.0, math.pi / 2, "a gimbal limit", "deg", RAD_PER_DEG)
ConeAngle = ranged("angle", 0.0, math.pi, "an angle", "deg", RAD_PER_DEG)
SmallAngle = ranged("angle", 0.0, RAD_PER_DEG, "an error angle", "deg", RAD_PER_DEG)
SignedSmallAngle = ranged("angle", -RAD_PER_DEG, RAD_PER_DEG, "an error angle", "deg", RAD_PER_DEG)
HalfField = ranged("angle", 1e-6, math.pi / 2, "a half field of view", "deg", RAD_PER_DEG)
Vector3 = tuple[float, float, float]
_SD = StrapdownConfig()


class StrapdownSpec(StrictModel):
    """A strapdown star tracker (``tracker.type: strapdown``; ``hardware.strapdown``): a
    circular field about the boresight, the detection limit, the stars a frame uses, the
    output rate, one star's centroid error at a reference magnitude, the solution's bias and
    low-frequency error (tracker axes x, boresight, z) and the exclusion angles of the
    boresight from the Sun, the Earth's limb and the Moon.  Defaults: a current commercial
    small-satellite unit (docs/your-mission.md)."""

    half_field: HalfField = _SD.half_field_rad
    mag_limit: Quantity("magnitude") = _SD.mag_limit
    min_stars: Annotated[int, Field(ge=2, le=100)] = _SD.min_stars
    max_stars: Annotated[int, Field(ge=2, le=100)] = _SD.max_stars
    update_rate: Quantity("frequency", positive=True) = _SD.update_rate_hz
    star_nea: SmallAngle = _SD.star_nea_rad
    nea_magnitude: Quantity("magnitude") = _SD.nea_magnitude
    bias: Annotated[list[SignedSmallAngle], Field(min_length=3, max_length=3)] = list(_SD.bias_rad)
    low_frequency: Annotated[list[SmallAngle], Field(min_length=3, max_length=3)] = list(
        _SD.low_frequency_rad
    )
    low_frequency_time: Quantity("time", positive=True) = _SD.low_frequency_time_s
    sun_exclusion: ConeAngle = _SD.sun_exclusion_rad
    earth_exclusion: ConeAngle = _SD.earth_exclusion_rad
    moon_exclusion: ConeAngle = _SD.moon_exclusion_rad

    @model_validator(mode="after")
    def _stars(self):
        if self.max_stars < self.min_stars:
            raise ValueError(
                f"max_stars ({self.max_stars}) must be at least min_stars ({self.min_stars})"
            )
        return self

    def config(self, C_tracker_from_pads) -> StrapdownConfig:
        """The library's configuration, on the mount ``C_tracker_from_pads``."""
        return StrapdownConfig(
            C_tracker_from_pads=tuple(map(tuple, C_tracker_from_pads)),
            half_field_rad=self.half_field,
            mag_limit=self.mag_limit,
            min_stars=self.min_stars,
            max_stars=self.max_stars,
            update_rate_hz=self.update_rate,
            star_nea_rad=self.star_nea,
            nea_magnitude=self.nea_magnitude,
            bias_rad=tuple(self.bias),
            low_frequency_rad=tuple(self.low_frequency),
            low_frequency_time_s=self.low_frequency_time,
            sun_exclusion_rad=self.sun_exclusion,
            earth_exclusion_rad=self.earth_exclusion,
            moon_exclusion_rad=self.moon_exclusion,
        )


class TrackerSpec(StrictModel):
    """The star tracker: ``type`` gimballed (the report's, Sec. 2.3.1: gimbal stops and
    mount) or strapdown (fixed in the body along ``boresight``, its first axis along
    ``outer_axis``; ``strapdown:`` its optics and errors)."""

    type: Literal["gimballed", "strapdown"] = "gimballed"
    strapdown: StrapdownSpec = StrapdownSpec()
    outer_limit: GimbalLimit = float(OUTER_LIMIT_RAD)  # the stops, +/-45 deg (as Rules')
    inner_limit: GimbalLimit = float(INNER_LIMIT_RAD)  # +/-15 deg
    boresight: Vector3 = (0.0, -1.0, 0.0)  # PADS axes, at zero gimbal angles
    outer_axis: Vector3 = (1.0, 0.0, 0.0)  # PADS axes

    @model_validator(mode="after")
    def _mount(self):
        tracker_mount(self.boresight, self.outer_axis)  # its ValueError is the message
        return self
