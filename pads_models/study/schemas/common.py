"""Building blocks shared by every study schema: strict frozen models and unit-checked
quantities (converted to SI once, here, at load time)."""

from __future__ import annotations

from decimal import Decimal, InvalidOperation
from typing import Annotated, Any, Literal, get_args, get_origin

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    model_validator,
)
from pydantic_core import InitErrorDetails, PydanticCustomError

from pads_models.units import UnitError, parse_quantity


class SourceFloat(float):
    """A float that remembers how it was written ("0.60"), for printed-precision checks."""

    text: str

    def __new__(cls, value, text: str):
        obj = super().__new__(cls, value)
        obj.text = text
        return obj

    def __deepcopy__(self, memo):
        return self

    def __reduce__(self):  # picklable, for worker processes
        return SourceFloat, (float(self), self.text)


def decimals_of(value: float) -> int:
    """Decimals as written in the file (0.60 -> 2), or of the shortest repr otherwise."""
    text = getattr(value, "text", repr(value))
    try:
        exponent = Decimal(text.replace("_", "")).as_tuple().exponent
    except InvalidOperation:
        return 0
    return max(-exponent, 0) if isinstance(exponent, int) else 0


def _admits_bool(annotation) -> bool:
    """Whether a field's type can hold true/false (pydantic would otherwise read them as 1/0)."""
    if annotation in (bool, object, Any):
        return True
    if get_origin(annotation) is Literal:
        return any(isinstance(a, bool) for a in get_args(annotation))
    return any(_admits_bool(a) for a in get_args(annotation))


def _has_bool(value) -> bool:
    if isinstance(value, bool):
        return True
    if isinstance(value, (list, tuple)):
        return any(_has_bool(v) for v in value)
    return False


def _holds(annotation, kinds: tuple[type, ...]) -> bool:
    """Whether a field's type holds values of one of ``kinds`` (not booleans), at any depth."""
    if isinstance(annotation, type) and annotation is not bool and issubclass(annotation, kinds):
        return True
    return any(_holds(a, kinds) for a in get_args(annotation))


def _what_it_holds(annotation) -> str:
    """What a field's type holds: a number, text, a mapping (a model), or "" (text or a
    mapping, or neither)."""
    if _holds(annotation, (int, float)):
        return "number"
    text, mapping = _holds(annotation, (str,)), _holds(annotation, (BaseModel,))
    return "text" if text and not mapping else "mapping" if mapping and not text else ""


_KEYS_REFUSING_BOOLEANS: dict[type, dict[str, str]] = {}  # per model, found on first use


def _keys_refusing_booleans(cls: type[BaseModel]) -> dict[str, str]:
    """The keys (names and aliases) of the model's fields whose type cannot hold true/false,
    each with what it holds instead (``_what_it_holds``)."""
    keys = _KEYS_REFUSING_BOOLEANS.get(cls)
    if keys is None:
        keys = _KEYS_REFUSING_BOOLEANS[cls] = {
            key: _what_it_holds(info.annotation)
            for name, info in cls.model_fields.items()
            if not _admits_bool(info.annotation)
            for key in (name, info.alias)
            if key is not None
        }
    return keys


def _boolean_message(holds: str, value) -> str:
    """What a key that cannot hold true/false says when given them."""
    if holds == "number":
        if isinstance(value, bool):
            return f"expected a number, not {str(value).lower()}"
        return "expected numbers, not true/false"
    hint = "YAML reads yes/no/on/off as true/false: quote it"
    if holds == "text" and isinstance(value, bool):
        return f"expected text, not {str(value).lower()} ({hint})"
    if holds == "mapping" and isinstance(value, bool):
        return f"expected a mapping of keys, not {str(value).lower()}"
    return f"true/false is not a value of this key ({hint} if it is text)"


def located_error(title: str, loc: tuple, message: str, value=None) -> ValidationError:
    """A validation error at ``loc`` (relative to the model being validated), for checks
    that involve several keys but belong to one of them."""
    return ValidationError.from_exception_data(
        title,
        [
            InitErrorDetails(
                type=PydanticCustomError("value_error", "{message}", {"message": message}),
                loc=loc,
                input=value,
            )
        ],
    )


class StrictModel(BaseModel):
    """Unknown keys, non-finite numbers and booleans where numbers go are refused; validated
    objects are immutable."""

    model_config = ConfigDict(
        extra="forbid",
        frozen=True,
        populate_by_name=True,
        arbitrary_types_allowed=True,
        allow_inf_nan=False,
    )

    @model_validator(mode="before")
    @classmethod
    def _no_booleans_for_numbers(cls, data):
        """One check of the model's keys, not a validator per field: pydantic's per-field
        validators cost every command 20-40 ms to build (benchmarks/RESULTS-startup.md)."""
        if isinstance(data, dict):
            refused = _keys_refusing_booleans(cls)
            for key, value in data.items():
                if key in refused and _has_bool(value):
                    raise located_error(
                        cls.__name__, (key,), _boolean_message(refused[key], value), value
                    )
        return data


class StudyHeader(StrictModel):
    """Keys every study has."""

    schema_: str = Field(alias="schema")
    title: str = ""
    description: str = ""
    parameters: dict[str, object] = Field(default_factory=dict)
    system: dict[str, object] | None = None  # the resolved system (study.system validates it)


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
            raise ValueError(
                f"expected a non-negative {text}"
                if minimum == 0
                else f"expected a {text} of at least {minimum:g}"
            )
        if maximum is not None and value > maximum:
            raise ValueError(f"expected a {text} of at most {maximum:g} (SI)")
        return value

    return check


def Quantity(
    kind: str, *, minimum: float | None = None, positive: bool = False, maximum: float | None = None
):
    """A float field written as a quantity of ``kind`` (``"5 min"``), stored in SI."""
    return Annotated[
        float,
        BeforeValidator(_quantity_parser(kind)),
        AfterValidator(_bounds(minimum, positive, maximum, kind.replace("_", " "))),
    ]


NonNegative = Annotated[float, Field(ge=0)]
Identifier = Annotated[str, Field(pattern=r"^[a-z0-9_]+$")]


def article(word: str) -> str:
    return "an" if word[0] in "aeiou" else "a"


def Between(low: float, high: float, what: str, why: str = ""):
    """A plain number from ``low`` to ``high`` (inclusive)."""
    note = f" ({why})" if why else ""

    def check(value: float) -> float:
        if not low <= value <= high:
            raise ValueError(
                f"expected {article(what)} {what} between {low:g} and {high:g}"
                f"{note}, got {value:.3g}"
            )
        return value

    return Annotated[float, AfterValidator(check)]


def IntBetween(low: int, high: int, what: str, why: str = ""):
    """A whole number from ``low`` to ``high`` (inclusive)."""
    note = f" ({why})" if why else ""

    def check(value: int) -> int:
        if not low <= value <= high:
            raise ValueError(
                f"expected {article(what)} {what} from {low} to {high}{note}, got {value}"
            )
        return value

    return Annotated[int, AfterValidator(check)]
