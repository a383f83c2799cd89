"""Denavit-Hartenberg tables: the two conventions, forward kinematics and Jacobian in numpy.

A :class:`DHTable` describes a serial arm of revolute (``R``) and prismatic (``P``) joints
with one row per joint, in one of two conventions that are kept as distinct, named kinds:

* ``"standard"`` (Denavit-Hartenberg 1955; Spong; Robotics Toolbox ``DH``), the one the
  dissertation uses (its Tables 5.1-5.8, 7.1, 7.2; docs/theory.md §5). Row i is the
  transform from frame i-1 to frame i::

      A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)

  Joint i moves about / along z_{i-1}; alpha_i and a_i are the twist and the length of the
  common normal of joint axes i and i+1; the last row's a is the distance from the last axis
  to the tool point.
* ``"modified"`` (Craig 1986; Robotics Toolbox ``MDH``). Row i holds alpha_{i-1}, a_{i-1},
  theta_i, d_i and is the transform::

      A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)

  Joint i moves about / along z_i; the tool point is placed by the ``tool`` transform.

In both, the tool pose is ``T = base · A_1 ··· A_n · tool``. The joint variable q_i enters
as ``theta_i = q_i + offset_i`` (R) or ``d_i = q_i + offset_i`` (P). The ``theta`` (R) and
``d`` (P) columns of a table hold the values at the *nominal* configuration (as in the
dissertation's tables), so ``q_nominal = theta - offset`` (R) or ``d - offset`` (P). Angles
are stored in radians, lengths in metres. A table has at most
:data:`ftpin.limits.MAX_URDF_JOINTS` rows.

The numpy :meth:`DHTable.forward_kinematics` and :meth:`DHTable.jacobian` are written from the
formulas above and are the independent reference the emitted URDF is checked against.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import InitVar, dataclass
from itertools import accumulate
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.checks import check_robot_name, float_array
from ftpin.errors import ConfigurationError, DesignError
from ftpin.limits import MAX_URDF_JOINTS, limit_error

__all__ = [
    "CONVENTIONS",
    "DEFAULT_PRISMATIC_LIMIT",
    "JOINT_TYPES",
    "Convention",
    "DHTable",
    "check_convention",
    "check_joint_types",
    "rot_x",
    "rot_z",
    "trans_x",
    "trans_z",
]

FloatArray = NDArray[np.float64]
Convention = Literal["standard", "modified"]

CONVENTIONS: tuple[str, ...] = ("standard", "modified")
"""The DH conventions a :class:`DHTable` can be written in."""

JOINT_TYPES: tuple[str, ...] = ("R", "P")
"""Joint type letters: ``R`` revolute, ``P`` prismatic."""

DEFAULT_PRISMATIC_LIMIT: float = 1.0
"""Default prismatic travel [m]: limits are ±max(1, 2|q_nominal|) when none are given."""


def rot_x(angle: float) -> FloatArray:
    """Homogeneous rotation about x by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def rot_z(angle: float) -> FloatArray:
    """Homogeneous rotation about z by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 1]])


def trans_x(length: float) -> FloatArray:
    """Homogeneous translation along x by ``length`` [m]."""
    T = np.eye(4)
    T[0, 3] = length
    return T


def trans_z(length: float) -> FloatArray:
    """Homogeneous translation along z by ``length`` [m]."""
    T = np.eye(4)
    T[2, 3] = length
    return T


def _check_rows(n: int) -> None:
    """Refuse a table of more than :data:`ftpin.limits.MAX_URDF_JOINTS` rows (joints)."""
    if n > MAX_URDF_JOINTS:
        raise limit_error(
            "the DH table's number of rows (joints)",
            n,
            "MAX_URDF_JOINTS",
            hint="Pinocchio's model of an arm grows with the cube of its joint count",
        )


def check_joint_types(value: object, n: int) -> str:
    """``value`` as n joint-type letters, upper case: ``R`` revolute, ``P`` prismatic.

    Raises:
        DesignError: Not a string of n letters R or P.
    """
    valid = f"{n} letter{'s' * (n != 1)} R or P"
    if not isinstance(value, str):
        raise DesignError(f"joint_types must be {valid}; got {value!r:.80}")
    types = value.strip().upper()
    if len(types) != n:
        raise DesignError(
            f"joint_types {value!r:.80} has {len(types)} letters for {n} columns; give {valid}"
        )
    for i, t in enumerate(types):
        if t not in JOINT_TYPES:
            raise DesignError(f"joint {i + 1}: unknown joint type {t!r}; give {valid}")
    return types


def check_convention(value: object) -> str:
    """``value`` as a DH convention name, lower case.

    Raises:
        DesignError: Not one of :data:`CONVENTIONS`.
    """
    conv = str(value).strip().lower()
    if conv not in CONVENTIONS:
        raise DesignError(f"unknown DH convention {value!r}; valid: {', '.join(CONVENTIONS)}")
    return conv


def _absent(value: object) -> bool:
    """None or an empty sequence: a column or transform that was not given."""
    try:
        return value is None or len(value) == 0  # type: ignore[arg-type]
    except TypeError:
        return False


def _column(values: object, n: int, what: str, allow_nan: bool = False) -> FloatArray:
    arr = float_array(values, f"DH column {what!r}")
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise DesignError(
            f"DH column {what!r} has shape {arr.shape}; expected {n} values (one per joint)"
        )
    bad = np.flatnonzero(~(np.isfinite(arr) | (allow_nan & np.isnan(arr))))
    if bad.size:
        raise DesignError(
            f"DH column {what!r}: row {bad[0] + 1} is {arr[bad[0]]}; "
            f"every value must be a finite number"
        )
    return arr


def _transform(T: object, what: str) -> FloatArray:
    M = np.eye(4) if _absent(T) else float_array(T, f"DH {what} transform")
    if M.shape != (4, 4):
        raise DesignError(
            f"DH {what} transform has shape {M.shape}; expected a 4x4 homogeneous matrix"
        )
    if not np.all(np.isfinite(M)):
        raise DesignError(f"DH {what} transform has non-finite entries")
    R = M[:3, :3]
    if (
        np.abs(R.T @ R - np.eye(3)).max() > 1e-9
        or abs(np.linalg.det(R) - 1.0) > 1e-9
        or np.abs(M[3] - [0, 0, 0, 1]).max() > 1e-12
    ):
        raise DesignError(
            f"DH {what} transform is not a rigid motion: its 3x3 block must be "
            f"a rotation (orthonormal, det +1) and its last row 0 0 0 1"
        )
    return M


def _frozen(arr: FloatArray) -> tuple[Any, ...]:
    """A column as a tuple of floats, a matrix as a tuple of such rows."""
    return tuple(map(tuple, arr.tolist())) if arr.ndim == 2 else tuple(arr.tolist())


@dataclass(frozen=True)
class DHTable:
    """A Denavit-Hartenberg table of a serial arm (see the module docstring for formulas).

    Build one with :meth:`standard` or :meth:`modified`. The constructor takes the same
    values with the convention first; it checks and converts them once (to tuples of floats,
    radians), so every field below holds checked values.

    Attributes:
        convention: ``"standard"`` or ``"modified"``.
        alpha: Link twists [rad] (modified: alpha_{i-1} in row i).
        a: Link lengths [m], >= 0 (modified: a_{i-1} in row i).
        theta: Joint angles [rad] at the nominal configuration (constant for P joints).
        d: Joint offsets along the axis [m] at the nominal configuration (constant for R).
        joint_types: One letter per joint, ``R`` or ``P`` (given empty: all revolute).
        offset: q = theta - offset (R, [rad]) or q = d - offset (P, [m]).
        mass: Link masses [kg] (link i moves with joint i), or None for "from geometry".
        lower: Lower joint limits in q [rad or m].
        upper: Upper joint limits in q [rad or m].
        base: Pose of frame 0 in the world (design) frame, 4x4 row tuples.
        tool: Pose of the tool frame in frame n, 4x4 row tuples.
        name: Robot name used when the table is emitted.
        degrees: (init only) the given angles are in degrees (see :meth:`standard`).
        normalize_lengths: (init only) rewrite rows with a < 0 (see :meth:`standard`).
    """

    convention: str
    alpha: tuple[float, ...]
    a: tuple[float, ...]
    theta: tuple[float, ...]
    d: tuple[float, ...]
    joint_types: str = ""
    offset: tuple[float, ...] = ()
    mass: tuple[float, ...] | None = None
    lower: tuple[float, ...] = ()
    upper: tuple[float, ...] = ()
    base: tuple[tuple[float, ...], ...] = ()
    tool: tuple[tuple[float, ...], ...] = ()
    name: str = "ftpin_arm"
    degrees: InitVar[bool] = False
    normalize_lengths: InitVar[bool] = False

    def __post_init__(self, degrees: bool, normalize_lengths: bool) -> None:
        conv = check_convention(self.convention)
        alpha = np.atleast_1d(float_array(self.alpha, "DH column 'alpha'"))
        if alpha.ndim != 1:
            raise DesignError(f"DH column 'alpha' must be 1-D, got shape {alpha.shape}")
        given = self.joint_types
        n = len(given.strip()) if isinstance(given, str) and given else len(alpha)
        _check_rows(n)
        if n == 0:
            raise DesignError("a DH table needs at least one joint (joint_types is empty)")
        if len(alpha) != n:
            raise DesignError(
                f"joint_types {given!r} names {n} joints but the table has {len(alpha)} rows"
            )
        types = check_joint_types(given or "R" * n, n)
        rev = np.array([t == "R" for t in types])
        cols = {k: _column(getattr(self, k), n, k) for k in ("alpha", "a", "theta", "d")}
        off = _column(0.0 if _absent(self.offset) else self.offset, n, "offset")
        lo, hi = (
            _column(np.nan if _absent(v) else v, n, k, allow_nan=True)
            for k, v in (("lower", self.lower), ("upper", self.upper))
        )
        if degrees:
            k = math.pi / 180.0
            cols["alpha"], cols["theta"] = cols["alpha"] * k, cols["theta"] * k
            off, lo, hi = (np.where(rev, v * k, v) for v in (off, lo, hi))
        mass = None if self.mass is None else _column(self.mass, n, "mass")
        base, tool = _transform(self.base, "base"), _transform(self.tool, "tool")
        if normalize_lengths:
            cols, off, base, tool = _normalize_lengths(conv, types, cols, off, base, tool)
        for i, a in enumerate(cols["a"]):
            if a < 0:
                raise DesignError(
                    f"row {i + 1}: link length a = {a} < 0; the {conv} DH convention measures "
                    f"a as a distance along the common normal (a >= 0). Use "
                    f"DHTable.{conv}(..., normalize_lengths=True) to rewrite it as the "
                    f"equivalent table (a -> -a, alpha -> -alpha, theta_i += 180 deg, "
                    f"theta_(i+1) -= 180 deg)"
                )
        for i, m in enumerate([] if mass is None else mass):
            if m <= 0:
                raise DesignError(
                    f"link{i + 1}: mass {m} kg is not positive; give a "
                    f"positive mass or no mass column (masses from geometry)"
                )
        check_robot_name(self.name)
        qn = np.where(rev, cols["theta"] - off, cols["d"] - off)
        default = np.where(rev, math.pi, np.maximum(DEFAULT_PRISMATIC_LIMIT, 2.0 * np.abs(qn)))
        lo, hi = np.where(np.isnan(lo), -default, lo), np.where(np.isnan(hi), default, hi)
        for i in np.flatnonzero(lo >= hi)[:1]:
            raise DesignError(
                f"joint{i + 1}: lower limit {lo[i]} >= upper limit {hi[i]}; need lower < upper"
            )
        values = {**cols, "offset": off, "lower": lo, "upper": hi, "base": base, "tool": tool}
        for key, arr in {**values, "mass": mass}.items():
            object.__setattr__(self, key, None if arr is None else _frozen(arr))
        object.__setattr__(self, "convention", conv)
        object.__setattr__(self, "joint_types", types)
        self.q_nominal  # noqa: B018 -- raises when the nominal configuration is off limits

    @classmethod
    def standard(cls, **columns: Any) -> DHTable:
        """A table in the standard convention, A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i).

        Args:
            alpha: Twists [rad, or deg with ``degrees=True``].
            a: Lengths [m], >= 0 (see ``normalize_lengths``).
            theta: Joint angles at the nominal configuration [rad or deg].
            d: Offsets along the axes at the nominal configuration [m].
            joint_types: e.g. ``"RRRRRR"`` (default all revolute).
            offset: Joint zero offsets (q = theta - offset for R, d - offset for P).
            mass: Optional link masses [kg], all positive.
            lower: Optional lower limits in q [rad or deg for R, m for P]; default -pi.
            upper: Optional upper limits; default +pi (prismatic: ±max(1, 2|q_nominal|) m).
            base: 4x4 pose of frame 0 in the world; default identity.
            tool: 4x4 pose of the tool in frame n; default identity.
            name: Robot name.
            degrees: Angles (alpha, theta, revolute offsets and limits) are in degrees.
            normalize_lengths: Rewrite rows with a < 0 as the equivalent table with a >= 0
                (a -> -a, alpha -> -alpha, theta_i += pi, theta_{i+1} -= pi or tool rotated).

        Every argument is a keyword (the fields of :class:`DHTable` but the convention).

        Raises:
            DesignError: On wrong lengths, non-finite values, unknown joint types, a < 0,
                non-positive masses or lower >= upper.
        """
        return cls("standard", **columns)

    @classmethod
    def modified(cls, **columns: Any) -> DHTable:
        """A table in the modified (Craig) convention, A_i = Rx(alpha_{i-1}) Tx(a_{i-1})
        Rz(theta_i) Tz(d_i); row i holds alpha_{i-1} and a_{i-1}.

        Arguments as for :meth:`standard`.
        """
        return cls("modified", **columns)

    def replace(self, **changes: Any) -> DHTable:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    # ------------------------------------------------------------------ properties
    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joint_types)

    @property
    def revolute(self) -> NDArray[np.bool_]:
        """(n,) True where the joint is revolute."""
        return np.array([t == "R" for t in self.joint_types])

    @property
    def base_matrix(self) -> FloatArray:
        """(4, 4) pose of frame 0 in the world frame."""
        return np.array(self.base, dtype=float)

    @property
    def tool_matrix(self) -> FloatArray:
        """(4, 4) pose of the tool frame in frame n."""
        return np.array(self.tool, dtype=float)

    def _raw_nominal(self) -> FloatArray:
        th, dd, off = np.array(self.theta), np.array(self.d), np.array(self.offset)
        return np.where(self.revolute, th - off, dd - off)

    @property
    def q_nominal(self) -> FloatArray:
        """(n,) nominal joint values q [rad or m], each within its limits.

        For revolute joints q = theta - offset, shifted by a multiple of 2 pi into
        [lower, upper] (the same pose).

        Raises:
            DesignError: A nominal value lies outside its joint's limits.
        """
        q, (lo, hi) = self._raw_nominal(), self.limits()
        turn = self.revolute & ~((lo - 1e-12 <= q) & (q <= hi + 1e-12))
        q[turn] += 2 * math.pi * np.ceil((lo[turn] - 1e-12 - q[turn]) / (2 * math.pi))
        for i in np.flatnonzero(~((lo - 1e-12 <= q) & (q <= hi + 1e-12)))[:1]:
            unit = "rad" if self.joint_types[i] == "R" else "m"
            raise DesignError(
                f"joint{i + 1}: nominal value {self._raw_nominal()[i]:.6g} "
                f"{unit} is outside its limits [{lo[i]:.6g}, {hi[i]:.6g}]"
            )
        return np.clip(q, lo, hi)

    def limits(self) -> tuple[FloatArray, FloatArray]:
        """(lower, upper) joint limits, each (n,) [rad or m]."""
        return np.array(self.lower), np.array(self.upper)

    # ------------------------------------------------------------------ kinematics
    def _q(self, q: ArrayLike | None) -> FloatArray:
        if q is None:
            return self.q_nominal
        arr = np.asarray(q, dtype=float)
        if arr.shape != (self.n,):
            raise ConfigurationError(
                f"joint configuration has shape {arr.shape}; this "
                f"{self.n}-joint table needs ({self.n},)"
            )
        if not np.all(np.isfinite(arr)):
            raise ConfigurationError("joint configuration has non-finite values")
        return arr

    def row_transforms(self, q: ArrayLike | None = None) -> FloatArray:
        """(n, 4, 4) the row transforms A_i at configuration q (default nominal).

        Standard: A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i); modified:
        A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i), with theta_i = q_i + offset_i
        (R) or d_i = q_i + offset_i (P).
        """
        qq = self._q(q)
        out = np.empty((self.n, 4, 4))
        for i, t in enumerate(self.joint_types):
            th = qq[i] + self.offset[i] if t == "R" else self.theta[i]
            dd = qq[i] + self.offset[i] if t == "P" else self.d[i]
            if self.convention == "standard":
                out[i] = rot_z(th) @ trans_z(dd) @ trans_x(self.a[i]) @ rot_x(self.alpha[i])
            else:
                out[i] = rot_x(self.alpha[i]) @ trans_x(self.a[i]) @ rot_z(th) @ trans_z(dd)
        return out

    def _frames(self, q: ArrayLike | None) -> list[FloatArray]:
        """World poses of frames 0..n: base · A_1 ··· A_i for i = 0..n."""
        return list(accumulate(self.row_transforms(q), np.matmul, initial=self.base_matrix))

    def joint_frames(self, q: ArrayLike | None = None) -> FloatArray:
        """(n, 4, 4) world poses of the frames whose z axis is joint i's axis.

        Standard: frame i-1 (base · A_1 ··· A_{i-1}); modified: frame i (base · A_1 ··· A_i).
        """
        frames = self._frames(q)
        return np.array(frames[:-1] if self.convention == "standard" else frames[1:])

    def forward_kinematics(self, q: ArrayLike | None = None) -> FloatArray:
        """(4, 4) world pose of the tool: base · A_1 ··· A_n · tool."""
        return self._frames(q)[-1] @ self.tool_matrix

    def jacobian(self, q: ArrayLike | None = None) -> FloatArray:
        """(6, n) geometric Jacobian at the tool point, world axes (rows vx vy vz wx wy wz).

        Column i is (z_i x (p_tool - o_i); z_i) for a revolute joint and (z_i; 0) for a
        prismatic one (docs/theory.md §5), z_i and o_i the axis direction and a point of joint i
        in the world. This equals Pinocchio's ``LOCAL_WORLD_ALIGNED`` frame Jacobian of the tool.

        Args:
            q: (n,) joint values [rad, m], or (N, n) for a stack; default nominal.
        """
        if q is not None and np.ndim(q) == 2:
            return np.stack([self.jacobian(row) for row in np.asarray(q, dtype=float)])
        frames = self.joint_frames(q)
        z, o = frames[:, :3, 2], frames[:, :3, 3]
        moment = np.cross(z, self.forward_kinematics(q)[:3, 3] - o)
        rev = self.revolute[:, None]
        return np.vstack([np.where(rev, moment, z).T, np.where(rev, z, 0.0).T])

    # ------------------------------------------------------------------ conversion
    def to_convention(self, convention: str) -> DHTable:
        """The same arm written in the other convention (same joints, tool pose, Jacobian).

        standard -> modified: row i keeps theta_i, d_i and takes alpha_{i-1}, a_{i-1} from
        standard row i-1 (row 1: 0, 0); the last standard row's Tx(a_n) Rx(alpha_n) moves
        into the tool. modified -> standard: the first row's Rx(alpha_0) Tx(a_0) moves into
        the base, row i takes alpha, a of modified row i+1, row n has alpha = a = 0.
        """
        conv = check_convention(convention)
        if conv == self.convention:
            return self
        al, a = list(self.alpha), list(self.a)
        if conv == "modified":
            new_al, new_a = [0.0, *al[:-1]], [0.0, *a[:-1]]
            base = self.base_matrix
            tool = trans_x(a[-1]) @ rot_x(al[-1]) @ self.tool_matrix
        else:
            new_al, new_a = [*al[1:], 0.0], [*a[1:], 0.0]
            base = self.base_matrix @ rot_x(al[0]) @ trans_x(a[0])
            tool = self.tool_matrix
        return self.replace(convention=conv, alpha=new_al, a=new_a, base=base, tool=tool)

    def rows(self, *, degrees: bool = False) -> list[dict[str, Any]]:
        """One dict per joint: alpha, a, theta, d, type, offset, lower, upper (and mass).

        Angles in radians, or degrees with ``degrees=True`` (revolute offsets and limits too).
        """
        k = 180.0 / math.pi if degrees else 1.0
        out = []
        for i, t in enumerate(self.joint_types):
            kr = k if t == "R" else 1.0
            row: dict[str, Any] = {
                "alpha": self.alpha[i] * k,
                "a": self.a[i],
                "theta": self.theta[i] * k,
                "d": self.d[i],
                "type": t,
                "offset": self.offset[i] * kr,
                "lower": self.lower[i] * kr,
                "upper": self.upper[i] * kr,
            }
            if self.mass is not None:
                row["mass"] = self.mass[i]
            out.append(row)
        return out

    def __str__(self) -> str:
        std = self.convention == "standard"
        sub = "i" if std else "i-1"
        form = "Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)" if std else "Rx(alpha_i-1) Tx(a_i-1) "
        form += "" if std else "Rz(theta_i) Tz(d_i)"
        heads = ["i", "type", f"alpha_{sub}[deg]", f"a_{sub}[m]", "theta_i[deg]", "d_i[m]"]
        heads += ["offset", "q_nominal", "lower", "upper"] + ["mass[kg]"] * (self.mass is not None)
        lines = []
        for i, (row, q) in enumerate(zip(self.rows(degrees=True), self.q_nominal, strict=True)):
            kq = 180.0 / math.pi if row["type"] == "R" else 1.0
            values = [row[k] for k in ("alpha", "a", "theta", "d", "offset")]
            values += [q * kq, row["lower"], row["upper"]]
            cells = [str(i + 1), row["type"], *(f"{v:.4f}" for v in values)]
            lines.append(cells + ([f"{row['mass']:.4g}"] if "mass" in row else []))
        widths = [max(len(h), *(len(r[j]) for r in lines)) for j, h in enumerate(heads)]
        fmt = "  ".join(f"{{:>{w}}}" for w in widths)
        out = [
            f"{self.name}: {self.convention} DH (A_i = {form}), {self.n} joints {self.joint_types}",
            "(offset, q_nominal and limits: deg for R, m for P)",
            fmt.format(*heads),
            *(fmt.format(*r) for r in lines),
        ]
        for what, M in (("base", self.base_matrix), ("tool", self.tool_matrix)):
            if not np.allclose(M, np.eye(4), atol=1e-12):
                text = np.array2string(M, precision=4, suppress_small=True).replace("\n", "")
                out.append(f"{what} = {text}")
        return "\n".join(out)

    @staticmethod
    def concatenate(tables: Sequence[DHTable], *, name: str | None = None) -> DHTable:
        """Join tables into one arm (each next table's base after the previous tool).

        Only tables of one convention can be joined; the first table's base and the last
        table's tool are kept and inner base/tool transforms must be identity.

        Raises:
            DesignError: Mixed conventions, no tables, or inner base/tool not identity.
        """
        if not tables:
            raise DesignError("concatenate needs at least one DH table")
        convs = {t.convention for t in tables}
        if len(convs) > 1:
            raise DesignError(
                f"cannot join DH tables of mixed conventions ({', '.join(sorted(convs))}); "
                f"convert them first with table.to_convention(...)"
            )
        for k, t in enumerate(tables):
            if k > 0 and not np.allclose(t.base_matrix, np.eye(4)):
                raise DesignError(f"table {k + 1} has a base transform; only the first may")
            if k < len(tables) - 1 and not np.allclose(t.tool_matrix, np.eye(4)):
                raise DesignError(f"table {k + 1} has a tool transform; only the last may")

        def cat(attr: str) -> tuple[float, ...]:
            return tuple(x for t in tables for x in getattr(t, attr))

        columns: dict[str, Any] = {
            k: cat(k) for k in ("alpha", "a", "theta", "d", "offset", "lower", "upper")
        }
        return tables[0].replace(
            **columns,
            joint_types="".join(t.joint_types for t in tables),
            mass=cat("mass") if all(t.mass is not None for t in tables) else None,
            tool=tables[-1].tool,
            name=name or tables[0].name,
        )


def _normalize_lengths(
    convention: str,
    types: str,
    cols: dict[str, FloatArray],
    off: FloatArray,
    base: FloatArray,
    tool: FloatArray,
) -> tuple[dict[str, FloatArray], FloatArray, FloatArray, FloatArray]:
    """Rewrite rows with a < 0 into the equivalent rows with a >= 0.

    Uses Tx(-a) Rx(alpha) = Rz(pi) Tx(a) Rx(-alpha) Rz(-pi) (and Rx, Tx commute): the leading
    Rz(pi) joins the z rotation before it (standard: theta_i of the same row; modified: theta
    of the previous row, or the base for row 1) and the trailing Rz(-pi) the z rotation after
    it (standard: the next row's theta, or the tool; modified: theta_i of the same row). A z
    rotation is added to theta and, for a revolute joint, to its offset, so q is unchanged.
    """
    al, a, th = cols["alpha"].copy(), cols["a"].copy(), cols["theta"].copy()
    off, base_m, tool_m, n = off.copy(), base.copy(), tool.copy(), len(types)
    for i in np.flatnonzero(a < 0).tolist():
        a[i], al[i] = -a[i], -al[i]
        before = i if convention == "standard" else i - 1  # the z rotations around the row
        for k, angle in ((before, math.pi), (before + 1, -math.pi)):
            if k < 0:
                base_m = base_m @ rot_z(angle)
            elif k == n:
                tool_m = rot_z(angle) @ tool_m
            else:
                th[k] += angle
                if types[k] == "R":
                    off[k] += angle
    cols = {**cols, "alpha": al, "a": a, "theta": th}
    return cols, off, base_m, tool_m
