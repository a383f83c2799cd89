"""Units of the joint values and of every index, derived from the task rows and joint types.

ftpin works in SI units with angles in radians. A task row is a linear velocity (``vx vy
vz``, [m/s]) or an angular one (``wx wy wz``, [rad/s]); a joint rate is [rad/s] (revolute,
continuous) or [m/s] (prismatic). Radians are dimensionless, so with p linear task rows out of
m, and L = metre:

* J[i, j] has unit L^(a_i - b_j), a_i = 1 for a linear row, b_j = 1 for a prismatic column
  (m, 1, 1 or 1/m).
* A minor det J[:, S] over m columns S is a sum of products of one entry per row and column:
  L^(p - k_S), k_S the number of prismatic joints in S. The manipulability w = sqrt(det J J^T)
  (4.1) = sqrt(sum_S det J[:, S]^2) (Cauchy-Binet) and the reduced manipulability w_S (4.3)
  therefore have the unit L^(p - k) when every m-column minor has the same k: all joints of
  one type (k = 0 revolute, k = m prismatic) or no redundancy (n = m, one minor). Else,
  with both joint types, they add terms of different units and the value depends on the
  length unit (reported as ``mixed``).
* The singular values (sigma_min) have one unit only when every entry of J has the same one:
  all task rows of one kind and all joints of one type; the condition number (6.7) is then
  dimensionless. Otherwise both depend on the length unit (``mixed``).
* H is the kinetic-energy metric: H[j, k] in [kg m^2], [kg m] or [kg] (two, one or no revolute
  joints). J H^-1 maps joint torques [N m] / forces [N] to task accelerations [m/s^2] /
  [rad/s^2]: its entry (i, k) has unit kg^-1 L^(a_i - 2 + b_k), and an m-column minor of it
  kg^-m L^(p - 2m + k_S). So d = w(J H^-1) (4.8) and every dynamic index of a failure (locked
  (4.10) and its physical form, free-swinging (4.19), mixed (4.23)) -- each a w of m columns
  of such a matrix -- has the unit kg^-m m^(p - 2m + k) under the same condition on k.
* Relative indices (rho_S (4.4), d_S / d) are ratios of like quantities: dimensionless.
* Limit-weighted indices (docs/theory.md §3): the velocity limits [rad/s | m/s] turn the
  entries of J diag(qdot_max) into task velocities, L^a_i s^-1, and the effort limits
  [N m | N] those of J H^-1 diag(tau_max) into task accelerations, L^a_i s^-2, whatever the
  joint type: w and w_S are then in m^p s^-m, the dynamic indices in m^p s^-2m, and neither
  is ever ``mixed``.

Unit strings: ``"1"`` for dimensionless, else products such as ``"m^3"``, ``"kg^-2 m^-2"``.

:data:`INDEX_NAMES` is the one table of index names -> words and unit: the map labels and
``.npz`` entries, the histogram axes and the statistics tables read it (a new index adds a row).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from types import MappingProxyType
from typing import Any

__all__ = [
    "INDEX_NAMES",
    "MIXED",
    "IndexUnits",
    "index_words",
    "joint_unit",
    "labelled",
    "power_unit",
]

MIXED = "mixed"
"""The unit of a quantity whose value depends on the length unit (joints of both types)."""

_LINEAR_ROWS = ("vx", "vy", "vz")

INDEX_NAMES: Mapping[str, tuple[str, str]] = MappingProxyType(
    {
        "manipulability": ("manipulability w", "manipulability"),
        "min_singular_value": ("minimum singular value", "min_singular_value"),
        "condition_number": ("condition number", "condition_number"),
        "dynamic_manipulability": ("dynamic manipulability d", "dynamic"),
        "min_relative": ("minimum relative manipulability", "relative"),
        "worst_relative": ("worst relative manipulability", "relative"),
        "min_reduced": ("minimum reduced manipulability", "manipulability"),
        "min_dynamic_locked": ("minimum locked dynamic index", "dynamic"),
        "min_dynamic_free": ("minimum free-swinging dynamic index", "dynamic"),
        "relative": ("relative manipulability", "relative"),
        "reduced": ("reduced manipulability", "manipulability"),
        "dynamic_locked": ("dynamic index, locked", "dynamic"),
        "dynamic_locked_published": (
            "dynamic index, locked (the dissertation's formula)",
            "dynamic",
        ),
        "dynamic_free": ("dynamic index, free-swinging", "dynamic"),
        "relative_dynamic_locked": ("relative dynamic index, locked", "relative"),
        "relative_dynamic_locked_published": (
            "relative dynamic index, locked (the dissertation's formula)",
            "relative",
        ),
        "relative_dynamic_free": ("relative dynamic index, free-swinging", "relative"),
    }
)
"""Index name (before any ``:``) -> (its words, the :class:`IndexUnits` field of its unit)."""


def index_words(name: str) -> str:
    """The words for an index name ``KIND[:ARG]`` of :data:`INDEX_NAMES`: ``"worst_relative:2"``
    -> ``"worst relative manipulability, 2 failures"``, ``"dynamic_free:j3"`` -> ``"dynamic
    index, free-swinging, j3"``.

    Raises:
        KeyError: ``KIND`` is not in :data:`INDEX_NAMES`.
    """
    kind, _, arg = name.partition(":")
    words = INDEX_NAMES[kind.strip().lower()][0]
    arg = arg.strip()
    if arg.isdigit():
        return f"{words}, {int(arg)} failure{'' if int(arg) == 1 else 's'}"
    return f"{words}, {arg}" if arg else words


def labelled(words: str, unit: str) -> str:
    """An axis label: ``"condition number [1]"``, ``"... [mixed units]"`` (:data:`MIXED`)."""
    return f"{words} [{'mixed units' if unit == MIXED else unit}]"


def joint_unit(joint_type: str) -> str:
    """The unit of a joint value: ``"m"`` for prismatic joints, else ``"rad"``."""
    return "m" if joint_type == "prismatic" else "rad"


def power_unit(kg: int, m: int, s: int = 0) -> str:
    """``kg^kg m^m s^s`` as a unit string (``"1"`` when all are 0; exponent 1 is not
    written)."""
    bases = (("kg", kg), ("m", m), ("s", s))
    parts = [base if e == 1 else f"{base}^{e}" for base, e in bases if e != 0]
    return " ".join(parts) or "1"


@dataclass(frozen=True)
class IndexUnits:
    """The unit of each quantity of a report, for one task and one arm (see module docstring).

    Attributes:
        q: Unit of each joint value, ``"rad"`` or ``"m"``.
        manipulability: Of w (4.1) and the reduced manipulabilities w_S (4.3).
        min_singular_value: Of sigma_min.
        condition_number: Of sigma_max / sigma_min (6.7).
        dynamic: Of d (4.8) and every dynamic index of a failure.
        relative: Of rho_S (4.4) and d_S / d: ``"1"``.
    """

    q: tuple[str, ...]
    manipulability: str
    min_singular_value: str
    condition_number: str
    dynamic: str
    relative: str = "1"

    @classmethod
    def of(
        cls, task_rows: Sequence[str], joint_types: Sequence[str], weighted: str | None = None
    ) -> IndexUnits:
        """Units for a task's rows and the arm's joint types (``revolute``, ``continuous``,
        ``prismatic``), with the indices limit-weighted by ``"effort"`` or ``"velocity"``
        (module docstring)."""
        m = len(task_rows)
        p = sum(r in _LINEAR_ROWS for r in task_rows)
        prismatic = sum(t == "prismatic" for t in joint_types)
        n = len(joint_types)
        if prismatic == 0 or prismatic == n or n == m:  # every m-column minor has k alike
            k = prismatic if n == m else (0 if prismatic == 0 else min(m, n))
            w = power_unit(0, p - k)
            d = power_unit(-m, p - 2 * m + k)
        else:
            w = d = MIXED
        rows_alike = p in (0, m)
        if rows_alike and (prismatic == 0 or prismatic == n):
            entry = (1 if p == m else 0) - (1 if prismatic == n else 0)
            smin, cond = power_unit(0, entry), "1"
        else:
            smin = cond = MIXED
        if weighted == "effort":
            d = power_unit(0, p, -2 * m)
        elif weighted == "velocity":
            w = power_unit(0, p, -m)
            alike = p in (0, m)
            smin = power_unit(0, 1 if p == m else 0, -1) if alike else MIXED
            cond = "1" if alike else MIXED
        return cls(
            q=tuple(joint_unit(t) for t in joint_types),
            manipulability=w,
            min_singular_value=smin,
            condition_number=cond,
            dynamic=d,
        )

    def of_index(self, name: str) -> str:
        """The unit of an index name ``KIND[:ARG]`` of :data:`INDEX_NAMES`.

        Raises:
            KeyError: ``KIND`` is not in :data:`INDEX_NAMES`.
        """
        return str(getattr(self, INDEX_NAMES[name.partition(":")[0].strip().lower()][1]))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict: ``{"q": [...], "manipulability": "m^3", ...}``."""
        return {**asdict(self), "q": list(self.q)}
