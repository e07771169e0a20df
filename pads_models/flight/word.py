"""The arithmetic a flight algorithm runs in (report Sec. 2.3.5, 5.0: the 16-bit DPA computing
in double precision), as a value: ``Arithmetic``.  Apart from the compiled kernels of
``flight.arithmetic`` so that naming an arithmetic (a study, a budget leaf) imports no numba."""

from __future__ import annotations

from dataclasses import dataclass

ARITHMETICS = ("float64", "float32", "fixed")
ROUNDINGS = ("round", "truncate")
MIN_WORD_BITS, MAX_WORD_BITS = 8, 64


@dataclass(frozen=True)
class Arithmetic:
    """How the Level-1 attitude is computed: ``kind`` float64, float32 or fixed;
    ``word_bits`` (fixed: 8 to 64; 64 and 32 for the floats); ``rounding`` of each
    fixed-point product (round or truncate; the floats round to nearest);
    ``renormalize_every`` K cycles (0: never)."""

    kind: str = "float64"
    word_bits: int = 64
    rounding: str = "round"
    renormalize_every: int = 1

    def __post_init__(self):
        if self.kind not in ARITHMETICS:
            raise ValueError(
                f"kind: unknown arithmetic {self.kind!r} (expected one of {', '.join(ARITHMETICS)})"
            )
        if self.rounding not in ROUNDINGS:
            raise ValueError(
                f"rounding: unknown rounding {self.rounding!r} (expected one of "
                f"{', '.join(ROUNDINGS)})"
            )
        if self.kind == "fixed" and not MIN_WORD_BITS <= self.word_bits <= MAX_WORD_BITS:
            raise ValueError(
                f"word_bits: expected a word length in bits from {MIN_WORD_BITS} "
                f"to {MAX_WORD_BITS}, got {self.word_bits}"
            )
        if self.kind != "fixed":
            bits = 64 if self.kind == "float64" else 32
            if self.word_bits != bits or self.rounding != "round":
                raise ValueError(
                    f"word_bits: {self.kind} has {bits}-bit words and rounds to nearest"
                )
        if self.renormalize_every < 0:
            raise ValueError(
                f"renormalize_every: expected 0 (never) or a number of cycles, "
                f"got {self.renormalize_every}"
            )

    @classmethod
    def of(
        cls,
        kind: str,
        word_bits: int | None = None,
        rounding: str = "round",
        renormalize_every: int = 1,
    ) -> Arithmetic:
        """The floats' word length implied (64, 32) when not given."""
        if word_bits is None:
            word_bits = {"float64": 64, "float32": 32}.get(kind, 32)
        return cls(kind, word_bits, rounding, renormalize_every)

    @property
    def label(self) -> str:
        renorm = {0: "no renorm", 1: "renorm every cycle"}.get(
            self.renormalize_every, f"renorm every {self.renormalize_every}"
        )
        if self.kind == "fixed":
            return f"{self.word_bits}-bit fixed, {self.rounding}, {renorm}"
        return f"{self.kind}, {renorm}"
