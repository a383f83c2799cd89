"""The arm under analysis: one object owning the Pinocchio model, its data and the tool frame.

An :class:`Arm` is built from a URDF (file or string) or an example-robot-data name. Its
joints are the actuated, non-mimic joints on the path from the root to the tool frame; every
other joint (fingers, other branches, mimic joints) is held at its reference value -- a mimic
joint at multiplier * leader + offset of its leader's (URDF ``<mimic>``) -- so
:attr:`Arm.model` is a Pinocchio model of the arm alone. A *configuration* in ftpin is one
value per arm joint, in :attr:`Arm.joint_names` order: an angle [rad] for revolute and
continuous joints, a displacement [m] for prismatic ones.
"""

from __future__ import annotations

import copy
import dataclasses
import os
import warnings
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from types import MappingProxyType

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ftpin.errors import (
    ConfigurationError,
    DynamicsUnavailableError,
    FailureSetError,
    FtpinError,
    FtpinWarning,
    UnknownFrameError,
    UnknownJointError,
    UnknownRobotError,
    UrdfError,
)
from ftpin.held_joints import (
    apply_mimic,
    apply_values,
    arm_values,
    check_state_values,
    middle_configuration,
    mimic_rules,
    reduce_model,
    warn_outside_limits,
)
from ftpin.indices import check_joint_set
from ftpin.io.files import as_path
from ftpin.io.srdf import (
    find_srdf_for,
    read_design_task,
    read_end_effectors,
    read_group_state_values,
    read_group_states,
)
from ftpin.io.urdf.check import UrdfInfo, check_dynamics, looks_like_xml, read_urdf
from ftpin.io.urdf.meshes import package_dir_list, safe_package_dirs_for
from ftpin.limits import MAX_SAMPLE_VALUES, limit_error
from ftpin.robots import BuiltinRobot, example_robot, known_robots
from ftpin.tasks import Task

__all__ = ["Arm", "check_seed"]

FloatArray = NDArray[np.float64]

_ARM_JOINT_TYPES = ("revolute", "continuous", "prismatic")
_REFERENCE_NAMES = ("nominal", "default", "home", "ready")


def _frame_names(model: pin.Model) -> list[str]:
    return list(dict.fromkeys(f.name for f in model.frames))


_FRAME_PREFERENCE = (
    pin.FrameType.BODY,
    pin.FrameType.OP_FRAME,
    pin.FrameType.FIXED_JOINT,
    pin.FrameType.JOINT,
    pin.FrameType.SENSOR,
)


def _frame_id(model: pin.Model, name: str) -> int:
    """Index of the frame called ``name``; a body frame wins over a joint frame of that name.

    ``Model.getFrameId`` raises when several frames share a name (a link and its joint) and
    returns ``nframes`` for a missing one, which crashes Jacobian routines: never pass a name
    through it unchecked.
    """
    matches = [(k, f.type) for k, f in enumerate(model.frames) if f.name == name]
    if not matches:
        raise UnknownFrameError(name, _frame_names(model))
    matches.sort(
        key=lambda kt: (
            _FRAME_PREFERENCE.index(kt[1]) if kt[1] in _FRAME_PREFERENCE else len(_FRAME_PREFERENCE)
        )
    )
    return int(matches[0][0])


class Arm:
    """A serial arm: Pinocchio model and data of its joints, and the tool frame.

    Build one with :meth:`from_urdf` or :meth:`from_example`; the constructor is internal.

    Attributes:
        name: Robot name (URDF ``<robot name>``, or the example name).
        model: Pinocchio model of the arm joints only (others held at reference).
        data: Pinocchio data for :attr:`model`.
        full_model: Pinocchio model of the whole URDF.
        joint_names: The arm's joints, root to tip.
        tip: Name of the tool frame.
        q_ref: Reference configuration, shape ``(n,)`` [rad | m].
        lower, upper: Joint limits, shape ``(n,)`` (``-inf``/``inf`` where unlimited).
        urdf_xml: The URDF text the arm was built from.
        urdf_path: Its file, or ``None`` when built from a string.
        package_dirs: Folders that ``package://`` mesh URIs resolve against.
        info: The checked URDF structure.
        reference_source: Where :attr:`q_ref` came from (e.g. ``"SRDF group_state 'default'"``).
        default_task: The task analysed by default: the design's task recorded in an SRDF
            written by ftpin, else ``"spatial"``.
    """

    def __init__(
        self,
        *,
        name: str,
        model: pin.Model,
        full_model: pin.Model,
        q_full_ref: FloatArray,
        joint_names: Sequence[str],
        tip: str,
        q_ref: FloatArray,
        urdf_xml: str,
        urdf_path: Path | None,
        package_dirs: Sequence[Path],
        info: UrdfInfo,
        reference_source: str,
        dynamics_problem: str | None,
        default_task: str = "spatial",
    ) -> None:
        self.name = name
        self.model = model
        self.data = model.createData()
        self.full_model = full_model
        self.q_full_ref = q_full_ref
        self.joint_names: tuple[str, ...] = tuple(joint_names)
        self.tip = tip
        self.tip_id = _frame_id(model, tip)
        self.urdf_xml = urdf_xml
        self.urdf_path = urdf_path
        self.package_dirs: tuple[Path, ...] = tuple(package_dirs)
        self.info = info
        self.reference_source = reference_source
        self._dynamics_problem = dynamics_problem
        jids = [int(model.getJointId(j)) for j in self.joint_names]
        self._idx_q = np.array([model.joints[j].idx_q for j in jids], dtype=np.intp)
        self._nq_joint = np.array([model.joints[j].nq for j in jids], dtype=np.intp)
        self._idx_v = np.array([model.joints[j].idx_v for j in jids], dtype=np.intp)
        kinds = [info.joints[j].type for j in self.joint_names]
        self.joint_types: tuple[str, ...] = tuple(kinds)
        lower = np.full(self.n, -np.inf)
        upper = np.full(self.n, np.inf)
        for k, j in enumerate(self.joint_names):
            uj = info.joints[j]
            if uj.type != "continuous":
                if uj.lower is not None:
                    lower[k] = uj.lower
                if uj.upper is not None:
                    upper[k] = uj.upper
        self.lower: FloatArray = lower
        self.upper: FloatArray = upper
        self.q_ref: FloatArray = np.asarray(q_ref, dtype=float).copy()
        self.q_ref.setflags(write=False)
        self.default_task: str = default_task

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_urdf(
        cls,
        urdf: str | os.PathLike[str],
        tip: str | None = None,
        *,
        srdf: str | os.PathLike[str] | None = None,
        reference: str | None = None,
        package_dirs: Sequence[str | os.PathLike[str]] | None = None,
        name: str | None = None,
    ) -> Arm:
        """Build the arm from a URDF file or a URDF XML string.

        Args:
            urdf: Path to a ``.urdf`` file, or the XML text itself.
            tip: Tool frame. Default: the SRDF ``end_effector`` when there is one, else the
                last frame of the longest chain (most actuated joints from the root).
            srdf: SRDF with ``group_state`` reference postures. Default: ``<stem>.srdf`` next
                to the URDF or in ``../srdf/`` (example-robot-data layout).
            reference: Name of the ``group_state`` to use as reference configuration.
                Default: the first of ``nominal``, ``default``, ``home``, ``ready`` that exists,
                else the middle of the joint limits.
            package_dirs: Folders for ``package://`` mesh URIs (viewer only). Default: the
                URDF's ROS package's parent (a folder with ``package.xml``), the URDF's folder.
            name: Robot name; default the URDF's ``<robot name>``.

        Raises:
            UrdfError: Unreadable or malformed URDF/SRDF (names the element and line).
            UnknownFrameError: ``tip`` is not a frame of the model (lists the frames).
            FtpinError: An argument of the wrong type (e.g. ``tip=5``).
        """
        _check_optional_str(tip, "tip (a frame name)")
        _check_optional_str(reference, "reference (an SRDF group_state name)")
        _check_optional_str(name, "name")
        xml, info = read_urdf(urdf)
        for message in info.warnings:
            warnings.warn(message, FtpinWarning, stacklevel=2)
        path: Path | None = None
        is_xml = isinstance(urdf, bytes) or (isinstance(urdf, str) and looks_like_xml(urdf))
        if not is_xml:
            path = Path(urdf).resolve()
        try:
            full = pin.buildModelFromXML(xml)
        except Exception as exc:  # pinocchio's message is generic; ours ran first
            raise UrdfError(
                f"Pinocchio could not build a model: {exc}", source=str(path or "<string>")
            ) from None
        srdf_path: Path | None = as_path(srdf, "SRDF") if srdf is not None else None
        if srdf_path is None and path is not None:
            srdf_path = find_srdf_for(path)
        states: dict[str, dict[str, float]] = {}
        end_effectors: list[str] = []
        design_task: str | None = None
        if srdf_path is not None:
            states = read_group_states(srdf_path)
            check_state_values(info, read_group_state_values(srdf_path), srdf_path)
            end_effectors = _srdf_end_effectors(srdf_path)
            design_task = read_design_task(srdf_path)
        if reference is not None and reference not in states:
            raise FtpinError(
                f"no group_state {reference!r} in "
                f"{srdf_path if srdf_path else '(no SRDF)'}; available: "
                f"{', '.join(states) or '(none)'}"
            )
        if tip is None:
            tip = next((e for e in end_effectors if full.existFrame(e)), None)
            if tip is None:
                tip = _default_tip(full, info)
        if not full.existFrame(tip):
            raise UnknownFrameError(tip, _frame_names(full))
        dirs = package_dir_list(package_dirs)
        if path is not None and not dirs:
            # ROS layout: package://pkg/... resolves in the package (a folder with a
            # package.xml) that holds the URDF; else next to the URDF
            dirs = [*safe_package_dirs_for(path), path.parent]
        arm = cls._build(
            full,
            info,
            xml,
            path,
            tip,
            states,
            reference,
            dirs,
            name or info.name or "robot",
        )
        if design_task is not None:
            arm.default_task = design_task
        return arm

    @classmethod
    def from_example(
        cls, name: str, tip: str | None = None, *, reference: str | None = None
    ) -> Arm:
        """Build an arm known by name: one shipped by example-robot-data, or one ftpin builds
        itself such as the dissertation's ``planar3r`` (see ``ftpin robots``).

        Raises:
            UnknownRobotError: Unknown name (lists the known ones).
            FtpinError: A ``reference`` the robot does not have (lists the valid ones), or an
                argument of the wrong type (e.g. ``from_example(5)``).
        """
        if not isinstance(name, str):
            raise UnknownRobotError(str(name), known_robots())
        _check_optional_str(tip, "tip (a frame name)")
        _check_optional_str(reference, "reference (an SRDF group_state name)")
        robot = example_robot(name)
        if isinstance(robot, BuiltinRobot):
            if reference is not None:
                raise FtpinError(
                    f"no reference {reference!r} for {robot.name!r}: it is built by ftpin, "
                    "without an SRDF; its one reference posture is ftpin's "
                    f"{tuple(robot.q_ref_deg)} deg (pass a configuration instead)"
                )
            arm = cls.from_urdf(robot.build(), tip=tip or robot.tip, name=robot.name)
            arm = arm.with_reference(np.radians(robot.q_ref_deg), "ftpin's reference posture")
            arm.default_task = robot.task
            return arm
        arm = cls.from_urdf(
            robot.urdf_path,
            tip=tip or robot.tip,
            srdf=robot.srdf_path,
            reference=reference or robot.reference,
            package_dirs=[robot.package_dir],
            name=robot.name,
        )
        if reference is None and robot.q_ref_deg is not None:
            arm = arm.with_reference(np.radians(robot.q_ref_deg), "ftpin's reference posture")
        arm.default_task = robot.task
        return arm

    def with_reference(self, q: ArrayLike, source: str = "given") -> Arm:
        """The same arm with another reference configuration ``q`` (shape ``(n,)``)."""
        Q = self.check_configuration(q)
        if Q.ndim != 1:
            raise ConfigurationError("a reference configuration has shape (n,)")
        arm = copy.copy(self)
        arm.data = self.model.createData()
        arm.q_ref = Q.copy()
        arm.q_ref.setflags(write=False)
        arm.reference_source = source
        return arm

    @classmethod
    def load(cls, robot: str | os.PathLike[str], tip: str | None = None, **kwargs: object) -> Arm:
        """An example name, a URDF path or a URDF string, whichever ``robot`` is; ``kwargs``
        go to :meth:`from_example` or :meth:`from_urdf` (an FtpinError names a wrong one)."""
        named = isinstance(robot, str) and robot.strip().lower() in known_robots()
        example = named and not Path(str(robot)).exists()
        valid = ("reference",) if example else ("srdf", "reference", "package_dirs", "name")
        if wrong := sorted(set(kwargs) - set(valid)):
            raise FtpinError(f"Arm.load({robot!r:.60}) takes tip, {', '.join(valid)}; not {wrong}")
        if example:
            return cls.from_example(robot, tip, **kwargs)  # type: ignore[arg-type]
        if isinstance(robot, str) and not looks_like_xml(robot) and not Path(robot).exists():
            looks_like_path = os.sep in robot or "." in Path(robot).name
            if not looks_like_path:
                raise UnknownRobotError(robot, known_robots())
        if str(robot).endswith(".xacro"):
            raise UrdfError(
                "xacro files are not URDF; expand it first (`xacro file.urdf.xacro > file.urdf`)",
                source=str(robot),
            )
        return cls.from_urdf(robot, tip, **kwargs)  # type: ignore[arg-type]

    @classmethod
    def _build(
        cls,
        full: pin.Model,
        info: UrdfInfo,
        xml: str,
        path: Path | None,
        tip: str,
        states: Mapping[str, Mapping[str, float]],
        reference: str | None,
        package_dirs: Sequence[Path],
        name: str,
    ) -> Arm:
        fid = _frame_id(full, tip)
        chain: list[int] = []
        j = int(full.frames[fid].parentJoint)
        while j > 0:
            chain.append(j)
            j = int(full.parents[j])
        chain.reverse()
        arm_joints: list[str] = []
        for jid in chain:
            jname = full.names[jid]
            uj = info.joints.get(jname)
            if uj is None:
                raise UrdfError(
                    f"joint {jname!r} of the Pinocchio model is not in the URDF",
                    source=str(path or "<string>"),
                )
            if uj.mimic is not None:
                continue
            if uj.type not in _ARM_JOINT_TYPES:
                raise FtpinError(
                    f"joint {jname!r} on the chain to {tip!r} is of type {uj.type!r}; ftpin "
                    f"analyses fixed-base arms whose joints are {', '.join(_ARM_JOINT_TYPES)}"
                )
            arm_joints.append(jname)
        if not arm_joints:
            raise FtpinError(
                f"no actuated joint between the root and frame {tip!r}; choose another tool frame"
            )

        # Reference configuration of the full model.
        q_full = middle_configuration(full, info)
        source = "middle of the joint limits"
        state_name = reference or next((s for s in _REFERENCE_NAMES if s in states), None)
        if state_name is not None:
            values = states[state_name]
            warn_outside_limits(info, values, f"SRDF group_state {state_name!r}")
            apply_values(full, q_full, values)
            missing = [j for j in arm_joints if j not in values]
            source = f"SRDF group_state {state_name!r}"
            if missing:
                source += f" (joints {', '.join(missing)} at the middle of their limits)"
        if any(j.mimic is not None for j in info.joints.values()):
            apply_mimic(full, q_full, info, mimic_rules(xml), arm_joints)

        lock_ids = [jid for jid in range(1, full.njoints) if full.names[jid] not in arm_joints]
        model = reduce_model(full, lock_ids, q_full) if lock_ids else full.copy()
        names_left = [model.names[i] for i in range(1, model.njoints)]
        if names_left != arm_joints:  # pragma: no cover - defensive, pinocchio keeps order
            raise FtpinError(f"internal: reduced model joints {names_left} != arm {arm_joints}")

        # Dynamics: the links that move with the arm must have physical inertia.
        problem = _dynamics_problem(model, info, arm_joints)
        q_ref = arm_values(full, q_full, arm_joints)
        return cls(
            name=name,
            model=model,
            full_model=full,
            q_full_ref=q_full,
            joint_names=arm_joints,
            tip=tip,
            q_ref=q_ref,
            urdf_xml=xml,
            urdf_path=path,
            package_dirs=package_dirs,
            info=info,
            reference_source=source,
            dynamics_problem=problem,
        )

    # ------------------------------------------------------------------ properties
    @property
    def n(self) -> int:
        """Number of arm joints."""
        return len(self.joint_names)

    @property
    def has_dynamics(self) -> bool:
        """Whether the moving links carry physical mass and inertia (dynamic indices defined)."""
        return self._dynamics_problem is None

    @property
    def dynamics_problem(self) -> str | None:
        """Why dynamic indices are unavailable, or ``None``."""
        return self._dynamics_problem

    def __repr__(self) -> str:
        return f"Arm({self.name!r}, n={self.n}, tip={self.tip!r})"

    # ------------------------------------------------------------------ names
    def joint_index(self, joint: str | int) -> int:
        """Column index of an arm joint given by name (or an index, checked).

        Raises:
            UnknownJointError: Not an arm joint (lists the arm's joints; says when the name is a
                joint of the URDF that is not on the arm's chain).
        """
        if isinstance(joint, (int, np.integer)) and not isinstance(joint, bool):
            if not 0 <= int(joint) < self.n:
                raise UnknownJointError(str(joint), self.joint_names, "arm joint index")
            return int(joint)
        if joint in self.joint_names:
            return self.joint_names.index(str(joint))
        note = ""
        if joint in self.info.joints:
            note = f"a URDF joint, but not an actuated joint on the chain to {self.tip!r}"
        raise UnknownJointError(str(joint), self.joint_names, "arm joint", note)

    def joint_indices(self, joints: Iterable[str | int] | str | int) -> tuple[int, ...]:
        """Column indices of several arm joints (see :meth:`joint_index`); no repeats.

        A single name or index counts as one joint (not as the characters of the name).
        """
        if isinstance(joints, (str, int, np.integer)):
            joints = [joints]
        try:
            given = list(joints)
        except TypeError:
            raise FailureSetError(
                f"joints are names or column indices, or a list of them; got {joints!r}"
            ) from None
        idx = tuple(self.joint_index(j) for j in given)
        return check_joint_set(idx, self.n, "named", self.joint_names)

    # ------------------------------------------------------------------ configurations
    def check_configuration(self, q: ArrayLike, *, warn_limits: bool = True) -> FloatArray:
        """Validate ftpin configuration(s): shape ``(n,)`` or ``(N, n)``, finite.

        Raises:
            ConfigurationError: Wrong length or non-finite values (names the row).

        Warns:
            FtpinWarning: Values outside the joint limits.
        """
        try:
            Q = np.asarray(q, dtype=float)
        except (TypeError, ValueError):
            raise ConfigurationError(f"configuration must be numbers; got {q!r}") from None
        if Q.ndim not in (1, 2) or Q.shape[-1] != self.n:
            raise ConfigurationError(
                f"configuration has shape {Q.shape}, but arm {self.name!r} has {self.n} joints "
                f"({', '.join(self.joint_names)}): give {self.n} values (or an (N, {self.n}) batch)"
            )
        if not np.all(np.isfinite(Q)):
            if Q.ndim == 1:
                raise ConfigurationError(f"configuration contains NaN or infinite values: {Q}")
            bad = int(np.nonzero(~np.all(np.isfinite(Q), axis=1))[0][0])
            raise ConfigurationError(f"configuration row {bad} contains NaN or infinite values")
        if warn_limits:
            out = (Q < self.lower - 1e-12) | (Q > self.upper + 1e-12)
            if np.any(out):
                cols = sorted({int(c) for c in np.nonzero(out)[-1]})
                names = ", ".join(
                    f"{self.joint_names[c]} [{self.lower[c]:.4g}, {self.upper[c]:.4g}]"
                    for c in cols
                )
                warnings.warn(
                    f"configuration outside the joint limits of {names}", FtpinWarning, stacklevel=2
                )
        return Q

    def to_pinocchio(self, q: ArrayLike) -> FloatArray:
        """Pinocchio configuration of :attr:`model` for an ftpin configuration.

        Continuous joints become (cos, sin); others are copied. Shape ``(nq,)``.
        """
        Q = self.check_configuration(q, warn_limits=False)
        if Q.ndim != 1:
            raise ConfigurationError("to_pinocchio takes one configuration of shape (n,)")
        out = np.zeros(self.model.nq)
        for k in range(self.n):
            i = self._idx_q[k]
            if self._nq_joint[k] == 2:
                out[i], out[i + 1] = np.cos(Q[k]), np.sin(Q[k])
            else:
                out[i] = Q[k]
        return out

    def from_pinocchio(self, qpin: ArrayLike) -> FloatArray:
        """ftpin configuration for a Pinocchio configuration of :attr:`model`."""
        qp = np.asarray(qpin, dtype=float)
        if qp.shape != (self.model.nq,):
            raise ConfigurationError(
                f"Pinocchio configuration must have shape ({self.model.nq},); got {qp.shape}"
            )
        out = np.empty(self.n)
        for k in range(self.n):
            i = self._idx_q[k]
            out[k] = np.arctan2(qp[i + 1], qp[i]) if self._nq_joint[k] == 2 else qp[i]
        return out

    def sample(
        self,
        count: int,
        *,
        seed: int | None = None,
        rng: np.random.Generator | None = None,
        unlimited_range: float = np.pi,
    ) -> FloatArray:
        """Uniform random configurations within the joint limits, shape ``(count, n)``.

        Unlimited (continuous) joints are sampled in ``[-unlimited_range, unlimited_range]``.

        Args:
            count: N >= 1, at most :data:`ftpin.limits.MAX_SAMPLE_VALUES` / n.
            seed: Seed of a new generator (ignored when ``rng`` is given).
            rng: A generator to draw from (e.g. to draw a large sample chunk by chunk).
            unlimited_range: Half-range for joints without limits [rad].
        """
        if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count <= 0:
            raise ConfigurationError(f"number of samples must be a positive integer; got {count!r}")
        if int(count) * self.n > MAX_SAMPLE_VALUES:
            raise limit_error(
                f"a sample of {int(count):,} configurations of {self.n} joints",
                f"{int(count) * self.n:,} values ({int(count) * self.n * 8 / 1e6:,.0f} MB)",
                "MAX_SAMPLE_VALUES",
                hint="draw it in chunks with rng= (sample_statistics does), or fewer",
            )
        if rng is None:
            rng = np.random.default_rng(None if seed is None else check_seed(seed))
        elif not isinstance(rng, np.random.Generator):
            raise ConfigurationError(f"rng must be a numpy.random.Generator; got {rng!r}")
        lo = np.where(np.isfinite(self.lower), self.lower, -unlimited_range)
        hi = np.where(np.isfinite(self.upper), self.upper, unlimited_range)
        return rng.uniform(lo, hi, size=(int(count), self.n))

    # ------------------------------------------------------------------ kinematics & dynamics
    @property
    def velocity_columns(self) -> NDArray[np.intp]:
        """Columns of Pinocchio's ``(6, nv)`` Jacobians (and rows/columns of ``crba``) that
        belong to :attr:`joint_names`, in order."""
        return self._idx_v

    def to_pinocchio_batch(self, Q: ArrayLike) -> FloatArray:
        """:meth:`to_pinocchio` for a batch ``(N, n)`` of checked configurations -> ``(N, nq)``."""
        A = self.check_configuration(Q, warn_limits=False)
        return self._pin_batch(np.atleast_2d(A))

    def _pin_batch(self, Q: FloatArray) -> FloatArray:
        out = np.zeros((Q.shape[0], self.model.nq))
        cont = self._nq_joint == 2
        plain = ~cont
        out[:, self._idx_q[plain]] = Q[:, plain]
        out[:, self._idx_q[cont]] = np.cos(Q[:, cont])
        out[:, self._idx_q[cont] + 1] = np.sin(Q[:, cont])
        return out

    def jacobian(
        self,
        q: ArrayLike,
        task: str | Sequence[str] | Task = "spatial",
        *,
        warn_limits: bool = True,
    ) -> FloatArray:
        """Task Jacobian at the tool frame, world-aligned (``LOCAL_WORLD_ALIGNED``).

        Rows are the task's rows of ``vx vy vz wx wy wz`` ([m/s] and [rad/s] per unit joint
        rate); columns follow :attr:`joint_names`.

        Args:
            q: Configuration ``(n,)`` or batch ``(N, n)``.
            task: Task selection (see :class:`ftpin.tasks.Task`).
            warn_limits: Warn about values outside the joint limits (callers that checked
                ``q`` already pass False, so a warning is given once).

        Returns:
            ``(m, n)`` or ``(N, m, n)``.
        """
        rows = list(Task.parse(task).indices)
        Q = self.check_configuration(q, warn_limits=warn_limits)
        single = Q.ndim == 1
        P = self._pin_batch(np.atleast_2d(Q))
        out = np.empty((P.shape[0], len(rows), self.n))
        ref = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        cols = self._idx_v
        for k in range(P.shape[0]):
            J6 = pin.computeFrameJacobian(self.model, self.data, P[k], self.tip_id, ref)
            out[k] = np.reshape(J6, (6, -1))[rows][:, cols]  # (6,) for a 1-joint model
        return out[0] if single else out

    def inertia(self, q: ArrayLike, *, warn_limits: bool = True) -> FloatArray:
        """Joint-space inertia matrix H(q) from CRBA, shape ``(n, n)`` or ``(N, n, n)``.

        Units: [kg m^2] between revolute joints, [kg] between prismatic ones.

        Raises:
            DynamicsUnavailableError: The moving links have no physical mass/inertia.
        """
        self.require_dynamics()
        Q = self.check_configuration(q, warn_limits=warn_limits)
        single = Q.ndim == 1
        P = self._pin_batch(np.atleast_2d(Q))
        out = np.empty((P.shape[0], self.n, self.n))
        cols = self._idx_v
        for k in range(P.shape[0]):
            M = np.reshape(pin.crba(self.model, self.data, P[k]), (self.model.nv,) * 2)
            M = np.triu(M) + np.triu(M, 1).T
            out[k] = M[np.ix_(cols, cols)]
        return out[0] if single else out

    def require_dynamics(self) -> None:
        """Raise :class:`DynamicsUnavailableError` when the arm has no physical inertia."""
        if self._dynamics_problem is not None:
            raise DynamicsUnavailableError(
                f"dynamic indices are unavailable for {self.name!r}: {self._dynamics_problem}"
            )

    def tip_placement(self, q: ArrayLike) -> pin.SE3:
        """World placement of the tool frame at ``q``."""
        qp = self.to_pinocchio(q)
        pin.framesForwardKinematics(self.model, self.data, qp)
        return self.data.oMf[self.tip_id].copy()

    # ------------------------------------------------------------------ failures
    def locked(self, joints: Iterable[str | int], q: ArrayLike | None = None) -> Arm:
        """The arm with ``joints`` locked at their values in ``q`` (``pin.buildReducedModel``).

        Args:
            joints: Arm joints to lock (names or column indices).
            q: Configuration the locked joints are held at; default :attr:`q_ref`.

        Returns:
            A new :class:`Arm` whose joints are the remaining ones, same tool frame.
        """
        idx = self.joint_indices(joints)
        if len(idx) >= self.n:
            raise FailureSetError(f"cannot lock all {self.n} joints of {self.name!r}")
        Q = self.q_ref if q is None else self.check_configuration(q, warn_limits=False)
        if Q.ndim != 1:
            raise ConfigurationError("locked() takes one configuration of shape (n,)")
        qp = self.to_pinocchio(Q)
        ids = [int(self.model.getJointId(self.joint_names[i])) for i in idx]
        model = reduce_model(self.model, ids, qp)
        keep = [self.joint_names[i] for i in range(self.n) if i not in idx]
        q_ref = np.array([Q[i] for i in range(self.n) if i not in idx])
        locked_names = ", ".join(self.joint_names[i] for i in idx)
        arm = Arm(
            name=f"{self.name} ({locked_names} locked)",
            model=model,
            full_model=self.full_model,
            q_full_ref=self.q_full_ref,
            joint_names=keep,
            tip=self.tip,
            q_ref=q_ref,
            urdf_xml=self.urdf_xml,
            urdf_path=self.urdf_path,
            package_dirs=self.package_dirs,
            info=self.info,
            reference_source=self.reference_source,
            dynamics_problem=self._dynamics_problem,
        )
        return arm

    # ------------------------------------------------------------------ pickling
    def __getstate__(self) -> dict[str, object]:
        """Pickled state, so an arm ships to Dask workers: the attributes without
        :attr:`data` (rebuilt from the model), with the read-only mappings of :attr:`info` as
        plain dicts (a ``mappingproxy`` does not pickle). Pinocchio models pickle exactly."""
        state = dict(self.__dict__)
        del state["data"]
        info = self.info
        proxies: dict[str, object] = {
            f.name: dict(getattr(info, f.name))
            for f in dataclasses.fields(info)
            if isinstance(getattr(info, f.name), MappingProxyType)
        }
        state["info"] = dataclasses.replace(info, **proxies)  # type: ignore[arg-type]
        state["_info_proxies"] = tuple(proxies)
        return state

    def __setstate__(self, state: dict[str, object]) -> None:
        """Restore :meth:`__getstate__`'s state: read-only mappings back, fresh data."""
        state = dict(state)
        names: tuple[str, ...] = state.pop("_info_proxies")  # type: ignore[assignment]
        info: UrdfInfo = state["info"]  # type: ignore[assignment]
        back: dict[str, object] = {k: MappingProxyType(getattr(info, k)) for k in names}
        state["info"] = dataclasses.replace(info, **back)  # type: ignore[arg-type]
        self.__dict__.update(state)
        self.data = self.model.createData()


# ---------------------------------------------------------------------- helpers
def _check_optional_str(value: object, what: str) -> None:
    if value is not None and not isinstance(value, str):
        raise FtpinError(f"{what} must be a string; got {value!r} of type {type(value).__name__}")


def check_seed(seed: object) -> int:
    """A random seed, checked to be a non-negative integer (what numpy accepts).

    Raises:
        ConfigurationError: Not an integer (``bool`` is not one), or negative.
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise ConfigurationError(f"a random seed must be a non-negative integer; got {seed!r}")
    if int(seed) < 0:
        raise ConfigurationError(f"a random seed must be a non-negative integer; got {int(seed)}")
    return int(seed)


def _srdf_end_effectors(path: Path) -> list[str]:
    return [e.parent_link for e in read_end_effectors(path)]


def _default_tip(full: pin.Model, info: UrdfInfo) -> str:
    """Last frame of the longest chain: the leaf body frame with most actuated joints above."""
    best: tuple[int, int] | None = None
    best_name = ""
    for k, fr in enumerate(full.frames):
        if fr.type != pin.FrameType.BODY:
            continue
        depth = 0
        j = int(fr.parentJoint)
        while j > 0:
            uj = info.joints.get(full.names[j])
            if uj is not None and uj.mimic is None:
                depth += 1
            j = int(full.parents[j])
        key = (depth, k)
        if best is None or key > best:
            best, best_name = key, fr.name
    if best is None:
        raise FtpinError("the model has no link frames")
    return best_name


def _dynamics_problem(model: pin.Model, info: UrdfInfo, joints: Sequence[str]) -> str | None:
    """Why the arm's inertia is not physical, or None."""
    moving: list[str] = []
    for fr in model.frames:
        if fr.type == pin.FrameType.BODY and fr.parentJoint > 0:
            moving.append(fr.name)
    try:
        check_dynamics(info, [m for m in moving if m in info.links], joints=joints)
    except DynamicsUnavailableError as exc:
        return str(exc)
    H = pin.crba(model, model.createData(), pin.neutral(model))
    H = np.triu(H) + np.triu(H, 1).T
    try:
        np.linalg.cholesky(H)
    except np.linalg.LinAlgError:
        return (
            "the joint-space inertia matrix is singular: some joint moves no mass "
            "(links without <inertial>)"
        )
    return None
