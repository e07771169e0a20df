"""Building blocks shared by every study schema: strict frozen models and unit-checked
quantities (converted to SI once, here, at load time)."""

from __future__ import annotations

from typing import Annotated

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field

from pads_models.units import UnitError, parse_quantity


class StrictModel(BaseModel):
    """Unknown keys are refused; validated objects are immutable."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True,
                              arbitrary_types_allowed=True)


class StudyHeader(StrictModel):
    """Keys every study has."""

    schema_: str = Field(alias="schema")
    title: str = ""
    description: str = ""
    parameters: dict[str, object] = Field(default_factory=dict)


def _quantity_parser(kind: str):
    def parse(value):
        try:
            return parse_quantity(value, kind)
        except UnitError as exc:
            raise ValueError(str(exc)) from None
    return parse


def _bounds(minimum: float | None, positive: bool, maximum: float | None, text: str):
    def check(value: float) -> float:
        if positive and not value > 0:
            raise ValueError(f"expected a positive {text}")
        if minimum is not None and value < minimum:
            raise ValueError(f"expected a non-negative {text}" if minimum == 0
                             else f"expected a {text} of at least {minimum:g}")
        if maximum is not None and value > maximum:
            raise ValueError(f"expected a {text} of at most {maximum:g} (SI)")
        return value
    return check


def Quantity(kind: str, *, minimum: float | None = None, positive: bool = False,
             maximum: float | None = None):
    """A float field written as a quantity of ``kind`` (``"5 min"``), stored in SI."""
    return Annotated[float, BeforeValidator(_quantity_parser(kind)),
                     AfterValidator(_bounds(minimum, positive, maximum, kind.replace("_", " ")))]


NonNegative = Annotated[float, Field(ge=0)]
Identifier = Annotated[str, Field(pattern=r"^[a-z0-9_]+$")]
