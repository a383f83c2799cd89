"""The arm under analysis: one object owning the Pinocchio model, its data and the tool frame.

An :class:`Arm` is built from a URDF (file, string or ``.urdf.xacro``) or an example-robot-data
name (:mod:`ftpin.arm_description` reads it). Its joints are the actuated, non-mimic joints on
the path from the root to the tool frame that are not held; every other joint (fingers, other
branches, held joints) is held at its reference value, and a mimic joint (URDF ``<mimic>``)
follows its leader -- held with it, or coupled to it in the model when the leader is an arm
joint (:mod:`ftpin.mimic`) -- so :attr:`Arm.model` is a Pinocchio model of the arm alone. A
*configuration* in ftpin is one value per arm joint, in :attr:`Arm.joint_names` order: an
angle [rad] for revolute and continuous joints, a displacement [m] for prismatic ones.
"""

from __future__ import annotations

import copy
import dataclasses
import inspect
import os
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ftpin.arm_description import ArmDescription, describe_arm, frame_id
from ftpin.errors import (
    ConfigurationError,
    DynamicsUnavailableError,
    FailureSetError,
    FtpinError,
    FtpinWarning,
    UnknownJointError,
    UnknownRobotError,
)
from ftpin.held_joints import apply_mimic, apply_values, reduce_model
from ftpin.indices import check_joint_set
from ftpin.io.urdf.model import UrdfJoint
from ftpin.io.xml import looks_like_xml
from ftpin.limits import MAX_SAMPLE_VALUES, limit_error
from ftpin.mimic import couple
from ftpin.robots import BuiltinRobot, example_robot, known_robots
from ftpin.tasks import Task

__all__ = ["Arm", "check_seed"]

FloatArray = NDArray[np.float64]


class Arm:
    """A serial arm: Pinocchio model and data of its joints, and the tool frame.

    Build one with :meth:`from_urdf` or :meth:`from_example`; the constructor is internal.

    Attributes:
        name: Robot name (URDF ``<robot name>``, or the example name).
        model: Pinocchio model of the arm joints only (others held at reference; followers of
            arm joints as Pinocchio mimic joints, with no configuration of their own).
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
        tip_source: How :attr:`tip` was chosen (given, the SRDF's end effector, ftpin's rule).
        mimics: The mimic joints that follow arm joints, coupled in :attr:`model`
            (:class:`ftpin.mimic.MimicJoint`).
        held: The joints held by request (``hold=``) -> the value [rad | m] they are held at.
        default_task: The task analysed by default: the design's task recorded in an SRDF
            written by ftpin, else ``"spatial"``.
    """

    def __init__(self, description: ArmDescription) -> None:
        self._description = d = description
        self.name = d.name
        self.mimics = d.mimics
        self.model = couple(d.plain_model, d.mimics)
        self.data = self.model.createData()
        self.full_model = d.full_model
        self.q_full_ref = d.q_full_ref
        self.joint_names: tuple[str, ...] = tuple(d.joint_names)
        self.tip = d.tip
        self.tip_source = d.tip_source
        self.held: dict[str, float] = dict(d.held)
        self.tip_id = frame_id(self.model, d.tip)
        self.urdf_xml = d.urdf_xml
        self.urdf_path = d.urdf_path
        self.package_dirs: tuple[Path, ...] = tuple(d.package_dirs)
        self.info = d.info
        self.reference_source = d.reference_source
        model = self.model
        jids = [int(model.getJointId(j)) for j in self.joint_names]
        self._idx_q = np.array([model.joints[j].idx_q for j in jids], dtype=np.intp)
        self._nq_joint = np.array([model.joints[j].nq for j in jids], dtype=np.intp)
        self._idx_v = np.array([model.joints[j].idx_v for j in jids], dtype=np.intp)
        joints = [d.info.joints[j] for j in self.joint_names]
        self.joint_types: tuple[str, ...] = tuple(j.type for j in joints)

        def limit(j: UrdfJoint, value: float | None, inf: float) -> float:
            return inf if j.type == "continuous" or value is None else value

        self.lower: FloatArray = np.array([limit(j, j.lower, -np.inf) for j in joints])
        self.upper: FloatArray = np.array([limit(j, j.upper, np.inf) for j in joints])
        self.q_ref: FloatArray = np.asarray(d.q_ref, dtype=float).copy()
        self.q_ref.setflags(write=False)
        self.default_task: str = d.default_task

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
        hold: Mapping[str, float | None] | Iterable[str] | None = None,
        xacro_args: Mapping[str, str] | None = None,
    ) -> Arm:
        """Build the arm from a URDF file, a ``.urdf.xacro`` file or a URDF XML string.

        Args:
            urdf: Path to a ``.urdf`` or ``.xacro`` file, or the URDF text itself.
            tip: Tool frame. Default: the SRDF ``end_effector`` when there is one, else the
                end of the longest chain without finger or gripper joints
                (:func:`ftpin.serial_chain.default_tip`); :attr:`tip_source` says which.
            srdf: SRDF with ``group_state`` reference postures. Default: ``<stem>.srdf`` next
                to the URDF or in ``../srdf/`` (example-robot-data layout).
            reference: Name of the ``group_state`` to use as reference configuration.
                Default: the first of ``nominal``, ``default``, ``home``, ``ready`` that exists,
                else the middle of the joint limits.
            package_dirs: Folders holding ROS packages, for ``package://`` mesh URIs and
                xacro's ``$(find pkg)``. Default: the parent of the ROS package holding the
                file (a folder with ``package.xml``), and the file's folder.
            name: Robot name; default the URDF's ``<robot name>``.
            hold: Joints taken out of the arm and held still: a mapping joint -> value
                [rad | m] (``None``: its value in the reference posture), or a list of
                names. Their mimic joints follow them.
            xacro_args: Values of a xacro file's ``$(arg NAME)`` arguments.

        Raises:
            UrdfError: Unreadable or malformed URDF/xacro/SRDF (names the element and line).
            UnknownFrameError: ``tip`` is not a frame of the model (lists the frames).
            ConfigurationError: A joint to hold that is not a joint of the URDF, or a value
                outside its limits (lists what is valid).
            FtpinError: An argument of the wrong type (e.g. ``tip=5``).
        """
        return cls(
            describe_arm(
                urdf,
                tip,
                srdf=srdf,
                reference=reference,
                package_dirs=package_dirs,
                name=name,
                hold=hold,
                xacro_args=xacro_args,
            )
        )

    @classmethod
    def from_example(
        cls,
        name: str,
        tip: str | None = None,
        *,
        reference: str | None = None,
        hold: Mapping[str, float | None] | Iterable[str] | None = None,
    ) -> Arm:
        """Build an arm known by name: one shipped by example-robot-data, or one ftpin builds
        itself such as the dissertation's ``planar3r`` (see ``ftpin robots``); ``hold`` as in
        :meth:`from_urdf`.

        Raises:
            UnknownRobotError: Unknown name (lists the known ones).
            FtpinError: A ``reference`` the robot does not have (lists the valid ones), or an
                argument of the wrong type (e.g. ``from_example(5)``).
        """
        robot = example_robot(name)
        posture = None
        if reference is None and robot.q_ref_deg is not None:  # the robot's own posture
            posture = [float(np.radians(v)) for v in robot.q_ref_deg]
        if isinstance(robot, BuiltinRobot):
            if reference is not None:
                raise FtpinError(
                    f"no reference {reference!r} for {robot.name!r}: it is built by ftpin, "
                    "without an SRDF; its one reference posture is ftpin's "
                    f"{tuple(robot.q_ref_deg)} deg (pass a configuration instead); a reference "
                    "(--reference) applies to URDF files with an SRDF and to the "
                    "example-robot-data arms"
                )
            source: Any = robot.build()
            kwargs: dict[str, Any] = {}
        else:
            source = robot.urdf_path
            kwargs = {"srdf": robot.srdf_path, "package_dirs": [robot.package_dir]}
            kwargs["reference"] = reference or robot.reference
        d = describe_arm(
            source, tip or robot.tip, name=robot.name, hold=hold, posture=posture, **kwargs
        )
        if tip is None:
            d = dataclasses.replace(d, tip_source="ftpin's choice for this robot")
        return cls(dataclasses.replace(d, default_task=robot.task))

    def with_reference(self, q: ArrayLike, source: str = "given") -> Arm:
        """The same arm with another reference configuration ``q`` (shape ``(n,)``)."""
        Q = self._one_configuration(q, "a reference", warn_limits=True)
        arm = copy.copy(self)
        arm.data = self.model.createData()
        arm.q_ref = Q.copy()
        arm.q_ref.setflags(write=False)
        arm.reference_source = source
        return arm

    @classmethod
    def load(cls, robot: str | os.PathLike[str], tip: str | None = None, **kwargs: object) -> Arm:
        """An example name, a URDF or xacro path or a URDF string, whichever ``robot`` is;
        ``kwargs`` go to :meth:`from_example` or :meth:`from_urdf` (an FtpinError names a wrong
        one)."""
        named = isinstance(robot, str) and robot.strip().lower() in known_robots()
        example = named and not Path(str(robot)).exists()
        build: Callable[..., Arm] = cls.from_example if example else cls.from_urdf
        valid = list(inspect.signature(build).parameters)[2:]  # after the robot and tip
        if wrong := sorted(set(kwargs) - set(valid)):
            why = ""
            if example:
                builtin = isinstance(example_robot(str(robot)), BuiltinRobot)
                why = (
                    f" ({robot} is a named arm and {'has no' if builtin else 'comes with its own'} "
                    "files; srdf, package_dirs and xacro_args (--srdf, --package-dir, "
                    "--xacro-arg) apply to a URDF or xacro file: pass the file's path instead)"
                )
            raise FtpinError(
                f"Arm.load({robot!r:.60}) takes tip, {', '.join(valid)}; not {wrong}{why}"
            )
        if isinstance(robot, str) and not example and not looks_like_xml(robot):
            if not (Path(robot).exists() or os.sep in robot or "." in Path(robot).name):
                raise UnknownRobotError(robot, known_robots())  # not even a path
        return build(robot, tip, **kwargs)

    # ------------------------------------------------------------------ properties
    @property
    def n(self) -> int:
        """Number of arm joints."""
        return len(self.joint_names)

    @property
    def has_dynamics(self) -> bool:
        """Whether the moving links carry physical mass and inertia (dynamic indices defined)."""
        return self.dynamics_problem is None

    @property
    def dynamics_problem(self) -> str | None:
        """Why dynamic indices are unavailable, or ``None``."""
        return self._description.dynamics_problem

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

    def _one_configuration(self, q: ArrayLike, what: str, warn_limits: bool = False) -> FloatArray:
        """:meth:`check_configuration` of one configuration, shape ``(n,)`` (``what`` takes it)."""
        Q = self.check_configuration(q, warn_limits=warn_limits)
        if Q.ndim != 1:
            raise ConfigurationError(f"{what} takes one configuration of shape (n,)")
        return Q

    def to_pinocchio(self, q: ArrayLike) -> FloatArray:
        """Pinocchio configuration of :attr:`model` for an ftpin configuration.

        Continuous joints become (cos, sin); others are copied. Shape ``(nq,)``.
        """
        return self._pin_batch(self._one_configuration(q, "to_pinocchio")[None])[0]

    def from_pinocchio(self, qpin: ArrayLike) -> FloatArray:
        """ftpin configuration for a Pinocchio configuration of :attr:`model`."""
        qp = np.asarray(qpin, dtype=float)
        if qp.shape != (self.model.nq,):
            raise ConfigurationError(
                f"Pinocchio configuration must have shape ({self.model.nq},); got {qp.shape}"
            )
        out = qp[self._idx_q]
        cont = self._idx_q[self._nq_joint == 2]
        out[self._nq_joint == 2] = np.arctan2(qp[cont + 1], qp[cont])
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
        ref = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

        def J(qp: FloatArray) -> FloatArray:
            J6 = pin.computeFrameJacobian(self.model, self.data, qp, self.tip_id, ref)
            return np.reshape(J6, (6, -1))[rows][:, self._idx_v]  # (6,) for a 1-joint model

        return self._each(q, warn_limits, (len(rows), self.n), J)

    def _each(
        self,
        q: ArrayLike,
        warn_limits: bool,
        shape: tuple[int, ...],
        compute: Callable[[FloatArray], FloatArray],
    ) -> FloatArray:
        """``compute`` of each Pinocchio configuration of checked ``q`` (``(n,)`` or
        ``(N, n)``), stacked: ``shape`` or ``(N, *shape)``."""
        Q = self.check_configuration(q, warn_limits=warn_limits)
        P = self._pin_batch(np.atleast_2d(Q))
        out = np.empty((P.shape[0], *shape))
        for k in range(P.shape[0]):
            out[k] = compute(P[k])
        return out[0] if Q.ndim == 1 else out

    def inertia(self, q: ArrayLike, *, warn_limits: bool = True) -> FloatArray:
        """Joint-space inertia matrix H(q) from CRBA, shape ``(n, n)`` or ``(N, n, n)``.

        Units: [kg m^2] between revolute joints, [kg] between prismatic ones.

        Raises:
            DynamicsUnavailableError: The moving links have no physical mass/inertia.
        """
        self.require_dynamics()
        cols = np.ix_(self._idx_v, self._idx_v)
        world = pin.Convention.WORLD  # Pinocchio 4.1's default crba is wrong on reused data
        # for a model with mimic joints; the WORLD one is not

        def H(qp: FloatArray) -> FloatArray:
            M = np.reshape(pin.crba(self.model, self.data, qp, world), (self.model.nv,) * 2)
            return (np.triu(M) + np.triu(M, 1).T)[cols]

        return self._each(q, warn_limits, (self.n, self.n), H)

    def require_dynamics(self) -> None:
        """Raise :class:`DynamicsUnavailableError` when the arm has no physical inertia."""
        if self.dynamics_problem is not None:
            raise DynamicsUnavailableError(
                f"dynamic indices are unavailable for {self.name!r}: {self.dynamics_problem}"
            )

    def tip_placement(self, q: ArrayLike) -> pin.SE3:
        """World placement of the tool frame at ``q``."""
        qp = self.to_pinocchio(q)
        pin.framesForwardKinematics(self.model, self.data, qp)
        return self.data.oMf[self.tip_id].copy()

    # ------------------------------------------------------------------ failures
    def locked(self, joints: Iterable[str | int], q: ArrayLike | None = None) -> Arm:
        """The arm with ``joints`` locked at their values in ``q`` (``pin.buildReducedModel``);
        the mimic joints of a locked joint lock with it.

        Args:
            joints: Arm joints to lock (names or column indices).
            q: Configuration the locked joints are held at; default :attr:`q_ref`.

        Returns:
            A new :class:`Arm` whose joints are the remaining ones, same tool frame.
        """
        idx = self.joint_indices(joints)
        if len(idx) >= self.n:
            raise FailureSetError(f"cannot lock all {self.n} joints of {self.name!r}")
        Q = self.q_ref if q is None else self._one_configuration(q, "locked()")
        plain = self._description.plain_model
        qp = pin.neutral(plain)
        apply_values(plain, qp, dict(zip(self.joint_names, Q, strict=True)))
        apply_mimic(plain, qp, self.mimics)
        names = [self.joint_names[i] for i in idx]
        gone = [m for m in self.mimics if m.leader in names]
        ids = [int(plain.getJointId(j)) for j in [*names, *(m.follower for m in gone)]]
        keep = [i for i in range(self.n) if i not in idx]
        d = dataclasses.replace(
            self._description,
            reference_source=self.reference_source,
            name=f"{self.name} ({', '.join(names)} locked)",
            plain_model=reduce_model(plain, ids, qp),
            mimics=tuple(m for m in self.mimics if m not in gone),
            joint_names=tuple(self.joint_names[i] for i in keep),
            q_ref=np.array([Q[i] for i in keep]),
            default_task="spatial",
        )
        return Arm(d)

    # ------------------------------------------------------------------ pickling
    def __getstate__(self) -> dict[str, object]:
        """Pickled state, so an arm ships to Dask workers: the attributes without
        :attr:`data` and :attr:`model` (rebuilt from the uncoupled model: Pinocchio 4.1 pickles
        a model with mimic joints into one that crashes). Pinocchio models pickle exactly."""
        state = dict(self.__dict__)
        del state["data"], state["model"]
        return state

    def __setstate__(self, state: dict[str, object]) -> None:
        """Restore :meth:`__getstate__`'s state: the model coupled again, fresh data."""
        self.__dict__.update(state)
        self.model = couple(self._description.plain_model, self.mimics)
        self.data = self.model.createData()


# ---------------------------------------------------------------------- helpers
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
