"""The points of a sweep: a product of grids, or Monte Carlo samples of fields varied about
the base spec (seeded), each a set of changes that :meth:`RunSpec.with_changes` applies."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np

from hydromj.errors import ParameterError
from hydromj.spec import RunSpec


def _number(text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ParameterError(f"{what}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise ParameterError(f"{what}: {text!r} is not finite")
    return value


def parse_grid(text: str) -> tuple[str, tuple]:
    """``GROUP.NAME=V1,V2,...`` or ``GROUP.NAME=START:STOP:N`` (N values, evenly spaced;
    ``START:STOP:Nlog`` for geometric spacing) -> (key, values)."""
    key, sep, values = text.partition("=")
    key = key.strip()
    if not sep or not key or not values.strip():
        raise ParameterError(f"--grid {text!r}: expected GROUP.NAME=V1,V2,... or =START:STOP:N")
    what = f"--grid {key}"
    if ":" in values:
        parts = values.split(":")
        if len(parts) != 3:
            raise ParameterError(f"{what}: a range is START:STOP:N, got {values!r}")
        start, stop = _number(parts[0], what), _number(parts[1], what)
        count_text = parts[2].strip()
        geometric = count_text.endswith("log")
        count_text = count_text.removesuffix("log")
        if not count_text.isdigit() or int(count_text) < 1:
            raise ParameterError(f"{what}: N in START:STOP:N must be a whole number >= 1")
        count = int(count_text)
        if geometric:
            if start <= 0 or stop <= 0:
                raise ParameterError(f"{what}: a geometric range needs START and STOP > 0")
            grid = np.geomspace(start, stop, count)
        else:
            grid = np.linspace(start, stop, count)
        return key, tuple(float(v) for v in grid)
    items = [v.strip() for v in values.split(",")]
    if any(not v for v in items):
        raise ParameterError(f"{what}: an empty value in {values!r}")
    return key, tuple(items)


def parse_vary(text: str) -> tuple[str, float]:
    """``GROUP.NAME=±20%`` (or ``+-20%``, ``20%``) -> (key, relative half-width 0.2)."""
    key, sep, amount = text.partition("=")
    key = key.strip()
    amount = amount.strip().removeprefix("±").removeprefix("+-")
    if not sep or not key or not amount.endswith("%"):
        raise ParameterError(f"--vary {text!r}: expected GROUP.NAME=±P%")
    fraction = _number(amount[:-1], f"--vary {key}") / 100.0
    if not 0 < fraction < 1:
        raise ParameterError(f"--vary {key}: the spread must be between 0 and 100 %")
    return key, fraction


@dataclasses.dataclass(frozen=True)
class Sweep:
    """A base spec and how its points differ: ``grids`` (a product) and ``vary`` (uniform
    ±fraction about the base value, ``samples`` draws from ``seed``) together make the
    points; grids alone, or samples alone, as given."""

    base: RunSpec
    grids: tuple[tuple[str, tuple], ...] = ()
    vary: tuple[tuple[str, float], ...] = ()
    samples: int = 0
    seed: int = 0

    def __post_init__(self) -> None:
        if self.vary and self.samples < 1:
            raise ParameterError("--vary needs --samples N (N >= 1)")
        if self.samples and not self.vary:
            raise ParameterError("--samples needs at least one --vary GROUP.NAME=±P%")
        if not self.grids and not self.samples:
            raise ParameterError("a sweep needs --grid or --samples with --vary")
        seen: set[str] = set()
        for key in self.swept:  # one key in two flags kept the second in silence
            if key in seen:
                raise ParameterError(f"{key}: swept twice (in two --grid or --vary flags)")
            seen.add(key)

    @property
    def swept(self) -> tuple[str, ...]:
        """The fields that change from point to point, in order."""
        return tuple(k for k, _ in self.grids) + tuple(k for k, _ in self.vary)

    def points(self) -> list[dict]:
        """Every point as its changes, grids outermost, samples innermost."""
        grid_points = [
            dict(zip([k for k, _ in self.grids], values, strict=True))
            for values in itertools.product(*(v for _, v in self.grids))
        ]
        if not self.samples:
            return grid_points
        rng = np.random.default_rng(self.seed)
        draws = rng.uniform(-1.0, 1.0, (self.samples, len(self.vary)))
        base = [self._base_value(key) for key, _ in self.vary]
        points = []
        for grid in grid_points or [{}]:
            for row in draws:
                point = dict(grid)
                for (key, fraction), value, u in zip(self.vary, base, row, strict=True):
                    point[key] = value * (1.0 + fraction * float(u))
                points.append(point)
        return points

    def _base_value(self, key: str) -> float:
        value = self.base.value(key)
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            raise ParameterError(f"--vary {key}: not a numeric field of the spec")
        return float(value)

    def specs(self) -> list[RunSpec]:
        """The run description of every point (checked as ``--set`` checks)."""
        return [self.base.with_changes(point) for point in self.points()]
