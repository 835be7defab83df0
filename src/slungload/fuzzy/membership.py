"""Membership functions, vectorised over numpy arrays, with MATLAB's parameter order.

Each class is a frozen dataclass holding the parameters in the order MATLAB's
Fuzzy Logic Toolbox uses (``trimf [a b c]``, ``gaussmf [sigma c]``, ...), so a
``.fis`` line ``MF1='NB':'gaussmf',[0.6 -3]`` maps to ``Gaussian(0.6, -3.0)``.
Calling an instance on an array returns the membership degrees, same shape, in
[0, 1]. Parameters are validated when the object is built; a bad parameter
raises :class:`slungload.errors.ConfigError` naming the function (and the set,
when a name is passed through :func:`make_mf`).

Notes
-----
The formulas are those of the MATLAB functions of the same name (trimf, trapmf,
gaussmf, gauss2mf, gbellmf, sigmf, zmf, smf). A degenerate side of a triangle
or trapezoid (``a == b``) is a vertical edge: the degree is 1 at ``x == b``.

"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from slungload.errors import ConfigError, shown

__all__ = [
    "MF_CLASSES",
    "Bell",
    "Gaussian",
    "Gaussian2",
    "MembershipFunction",
    "SShape",
    "Sigmoid",
    "Trapezoid",
    "Triangle",
    "ZShape",
    "make_mf",
]

# Integer codes shared with the compiled evaluator (slungload.fuzzy.compiled).
CODE_TRIMF = 0
CODE_TRAPMF = 1
CODE_GAUSSMF = 2
CODE_GAUSS2MF = 3
CODE_GBELLMF = 4
CODE_SIGMF = 5
CODE_ZMF = 6
CODE_SMF = 7


def _fail(cls_name: str, msg: str) -> ConfigError:
    return ConfigError(f"{cls_name}: {msg}")


@dataclass(frozen=True)
class MembershipFunction:
    """Base class: a membership function of one variable with MATLAB-ordered parameters."""

    matlab_name: ClassVar[str] = ""
    code: ClassVar[int] = -1

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, int | float) or isinstance(value, bool):
                raise _fail(
                    self.matlab_name, f"parameter {f.name} must be a number, got {shown(value)}"
                )
            if not math.isfinite(float(value)):
                raise _fail(
                    self.matlab_name, f"parameter {f.name} must be finite, got {shown(value)}"
                )
            object.__setattr__(self, f.name, float(value))
        self._validate()

    def _validate(self) -> None:
        """Check the relations between the parameters (finiteness is checked already).

        Sets whose parameters may take any finite values keep this empty check.
        """

    @property
    def params(self) -> tuple[float, ...]:
        """Parameters in MATLAB's order."""
        return tuple(getattr(self, f.name) for f in fields(self))

    def __call__(self, x: ArrayLike) -> NDArray[np.float64]:
        """Return the membership degrees of ``x`` (any shape), same shape, in [0, 1]."""
        # Very narrow sets overflow intermediate ratios to inf; the limits taken
        # (0 or 1) are the exact degrees, so the overflow is not an error.
        with np.errstate(over="ignore", divide="ignore"):
            return self._eval(np.asarray(x, dtype=np.float64))

    def _eval(self, x: NDArray[np.float64]) -> NDArray[np.float64]:  # pragma: no cover
        raise NotImplementedError

    def scaled(self, src: tuple[float, float], dst: tuple[float, float]) -> MembershipFunction:
        """Return the same shape mapped affinely from universe ``src`` onto ``dst``."""
        s = (dst[1] - dst[0]) / (src[1] - src[0])

        def pos(v: float) -> float:
            return dst[0] + (v - src[0]) * s

        return self._scaled(pos, s)

    def _scaled(self, pos, s: float) -> MembershipFunction:  # pragma: no cover
        raise NotImplementedError


@dataclass(frozen=True)
class Triangle(MembershipFunction):
    """Triangular set, MATLAB ``trimf [a b c]``: feet ``a``, ``c``, peak ``b`` (a <= b <= c)."""

    a: float
    b: float
    c: float
    matlab_name: ClassVar[str] = "trimf"
    code: ClassVar[int] = CODE_TRIMF

    def _validate(self) -> None:
        if not (self.a <= self.b <= self.c):
            raise _fail("trimf", f"needs a <= b <= c, got [{self.a} {self.b} {self.c}]")
        if self.a == self.c:
            raise _fail("trimf", f"needs a < c (non-zero width), got [{self.a} {self.b} {self.c}]")

    def _eval(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        a, b, c = self.a, self.b, self.c
        left = (x - a) / (b - a) if b > a else np.where(x >= b, 1.0, 0.0)
        right = (c - x) / (c - b) if c > b else np.where(x <= b, 1.0, 0.0)
        y = np.clip(np.minimum(left, right), 0.0, 1.0)
        return np.where(x == b, 1.0, y)

    def _scaled(self, pos, s: float) -> Triangle:
        return Triangle(pos(self.a), pos(self.b), pos(self.c))


@dataclass(frozen=True)
class Trapezoid(MembershipFunction):
    """Trapezoidal set, MATLAB ``trapmf [a b c d]``: feet a, d, shoulders b, c (a<=b<=c<=d)."""

    a: float
    b: float
    c: float
    d: float
    matlab_name: ClassVar[str] = "trapmf"
    code: ClassVar[int] = CODE_TRAPMF

    def _validate(self) -> None:
        if not (self.a <= self.b <= self.c <= self.d):
            raise _fail(
                "trapmf",
                f"needs a <= b <= c <= d, got [{self.a} {self.b} {self.c} {self.d}]",
            )
        if self.a == self.d:
            raise _fail("trapmf", "needs a < d (non-zero width)")

    def _eval(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        a, b, c, d = self.a, self.b, self.c, self.d
        left = (x - a) / (b - a) if b > a else np.where(x >= b, 1.0, 0.0)
        right = (d - x) / (d - c) if d > c else np.where(x <= c, 1.0, 0.0)
        y = np.clip(np.minimum(left, right), 0.0, 1.0)
        return np.where((x >= b) & (x <= c), 1.0, y)

    def _scaled(self, pos, s: float) -> Trapezoid:
        return Trapezoid(pos(self.a), pos(self.b), pos(self.c), pos(self.d))


@dataclass(frozen=True)
class Gaussian(MembershipFunction):
    """Gaussian set, MATLAB ``gaussmf [sigma c]``: ``exp(-(x - c)^2 / (2 sigma^2))``, sigma > 0."""

    sigma: float
    c: float
    matlab_name: ClassVar[str] = "gaussmf"
    code: ClassVar[int] = CODE_GAUSSMF

    def _validate(self) -> None:
        if self.sigma <= 0.0:
            raise _fail("gaussmf", f"needs sigma > 0, got sigma = {self.sigma}")

    def _eval(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.exp(-((x - self.c) ** 2) / (2.0 * self.sigma**2))

    def _scaled(self, pos, s: float) -> Gaussian:
        return Gaussian(self.sigma * s, pos(self.c))


@dataclass(frozen=True)
class Gaussian2(MembershipFunction):
    """Two-sided Gaussian, MATLAB ``gauss2mf [sig1 c1 sig2 c2]``.

    Left of ``c1`` the curve is ``gaussmf [sig1 c1]``, right of ``c2`` it is
    ``gaussmf [sig2 c2]``, 1 in between; if ``c1 > c2`` the product of the two
    one-sided curves (peak below 1), as in MATLAB.
    """

    sig1: float
    c1: float
    sig2: float
    c2: float
    matlab_name: ClassVar[str] = "gauss2mf"
    code: ClassVar[int] = CODE_GAUSS2MF

    def _validate(self) -> None:
        if self.sig1 <= 0.0 or self.sig2 <= 0.0:
            raise _fail("gauss2mf", f"needs sig1 > 0 and sig2 > 0, got {self.sig1}, {self.sig2}")

    def _eval(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        left = np.where(x <= self.c1, np.exp(-((x - self.c1) ** 2) / (2 * self.sig1**2)), 1.0)
        right = np.where(x >= self.c2, np.exp(-((x - self.c2) ** 2) / (2 * self.sig2**2)), 1.0)
        return left * right

    def _scaled(self, pos, s: float) -> Gaussian2:
        return Gaussian2(self.sig1 * s, pos(self.c1), self.sig2 * s, pos(self.c2))


@dataclass(frozen=True)
class Bell(MembershipFunction):
    """Generalised bell, MATLAB ``gbellmf [a b c]``: ``1 / (1 + |(x - c)/a|^(2b))``, a, b > 0."""

    a: float
    b: float
    c: float
    matlab_name: ClassVar[str] = "gbellmf"
    code: ClassVar[int] = CODE_GBELLMF

    def _validate(self) -> None:
        if self.a <= 0.0 or self.b <= 0.0:
            raise _fail("gbellmf", f"needs width a > 0 and slope b > 0, got a={self.a}, b={self.b}")

    def _eval(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        return 1.0 / (1.0 + np.abs((x - self.c) / self.a) ** (2.0 * self.b))

    def _scaled(self, pos, s: float) -> Bell:
        return Bell(self.a * s, self.b, pos(self.c))


@dataclass(frozen=True)
class Sigmoid(MembershipFunction):
    """Sigmoid, MATLAB ``sigmf [a c]``: ``1 / (1 + exp(-a (x - c)))``; a is the slope (1/unit)."""

    a: float
    c: float
    matlab_name: ClassVar[str] = "sigmf"
    code: ClassVar[int] = CODE_SIGMF

    def _eval(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        z = -self.a * (x - self.c)
        return 1.0 / (1.0 + np.exp(z))  # exp overflow -> inf -> degree 0, exact

    def _scaled(self, pos, s: float) -> Sigmoid:
        return Sigmoid(self.a / s, pos(self.c))


def _spline_rise(x: NDArray[np.float64], a: float, b: float) -> NDArray[np.float64]:
    """MATLAB's smf: 0 below a, 1 above b, two quadratic pieces meeting at (a+b)/2."""
    m = 0.5 * (a + b)
    w = b - a
    lo = 2.0 * ((x - a) / w) ** 2
    hi = 1.0 - 2.0 * ((x - b) / w) ** 2
    y = np.where(x <= m, lo, hi)
    y = np.where(x <= a, 0.0, y)
    return np.where(x >= b, 1.0, y)


@dataclass(frozen=True)
class ZShape(MembershipFunction):
    """Z-shaped spline, MATLAB ``zmf [a b]``: 1 below a, 0 above b (a < b)."""

    a: float
    b: float
    matlab_name: ClassVar[str] = "zmf"
    code: ClassVar[int] = CODE_ZMF

    def _validate(self) -> None:
        if not self.a < self.b:
            raise _fail("zmf", f"needs a < b, got [{self.a} {self.b}]")

    def _eval(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        return 1.0 - _spline_rise(x, self.a, self.b)

    def _scaled(self, pos, s: float) -> ZShape:
        return ZShape(pos(self.a), pos(self.b))


@dataclass(frozen=True)
class SShape(MembershipFunction):
    """S-shaped spline, MATLAB ``smf [a b]``: 0 below a, 1 above b (a < b)."""

    a: float
    b: float
    matlab_name: ClassVar[str] = "smf"
    code: ClassVar[int] = CODE_SMF

    def _validate(self) -> None:
        if not self.a < self.b:
            raise _fail("smf", f"needs a < b, got [{self.a} {self.b}]")

    def _eval(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        return _spline_rise(x, self.a, self.b)

    def _scaled(self, pos, s: float) -> SShape:
        return SShape(pos(self.a), pos(self.b))


MF_CLASSES: dict[str, type[MembershipFunction]] = {
    cls.matlab_name: cls
    for cls in (Triangle, Trapezoid, Gaussian, Gaussian2, Bell, Sigmoid, ZShape, SShape)
}


def make_mf(kind: str, params: ArrayLike, where: str = "") -> MembershipFunction:
    """Build a membership function from its MATLAB name and parameter vector.

    Parameters
    ----------
    kind : str
        MATLAB name: one of ``trimf, trapmf, gaussmf, gauss2mf, gbellmf, sigmf, zmf, smf``.
    params : array_like, shape (n,)
        Parameters in MATLAB's order; ``n`` must match the function.
    where : str
        Context for error messages, e.g. ``"input 'e', set 'NB'"``.

    Raises
    ------
    ConfigError
        Unknown kind, wrong number of parameters, or parameters out of their domain;
        the message starts with ``where``.

    """
    prefix = f"{where}: " if where else ""
    if not isinstance(kind, str):
        raise ConfigError(f"{prefix}the membership function name must be a string, got {kind!r}")
    cls = MF_CLASSES.get(kind)
    if cls is None:
        raise ConfigError(
            f"{prefix}unknown membership function {kind!r}; allowed: {', '.join(MF_CLASSES)}"
        )
    try:
        values = [float(v) for v in np.asarray(params, dtype=object).ravel()]
    except (TypeError, ValueError):
        raise ConfigError(f"{prefix}{kind} parameters must be numbers, got {params!r}") from None
    n = len(fields(cls))
    if len(values) != n:
        names = " ".join(f.name for f in fields(cls))
        raise ConfigError(f"{prefix}{kind} takes {n} parameters [{names}], got {len(values)}")
    try:
        return cls(*values)
    except ConfigError as exc:
        raise ConfigError(f"{prefix}{exc}") from None
