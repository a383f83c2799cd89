"""A MeshCat view of one failure scenario: the arm, its failed joints, ellipsoids, motions.

:class:`FailureScene` draws one analysed scenario (a :class:`ftpin.analysis.Report` from
:func:`ftpin.analyze`), as a list of MeshCat commands:

1. the arm drawn at q from its URDF visuals (:mod:`ftpin.viz.visuals`: meshes outside their
   package or the URDF's folder are left out, with a warning);
2. markers on the failed joints -- locked joints red with a ring and a padlock, free-swinging
   joints amber with a rotation arrow, working joints a thin grey ring; primitive and STL
   link geometry of failed joints is recoloured too (DAE meshes cannot be, so the rings are
   what marks them);
3. the manipulability ellipsoid {J_v qd : |qd| <= 1} at the tool before and after the failure
   (rotational on request), and optionally the acceleration ellipsoid {J H^-1 tau : |tau| <= 1}
   (:mod:`ftpin.viz.ellipsoids`), translucent;
4. an animation of the self-motion that is still possible (tool held still) followed by the
   free-swinging joints falling under gravity (:mod:`ftpin.viz.motion`);
5. a floor under the arm and a camera framing the arm over the whole animation
   (:mod:`ftpin.viz.framing`), and a panel naming the scenario and its indices
   (:mod:`ftpin.viz.summary`).

The commands can be replayed into a live viewer on 127.0.0.1 (:meth:`FailureScene.show`) or
packed into one self-contained HTML file (:meth:`FailureScene.save_html`).
"""

from __future__ import annotations

import itertools
import math
import os
import re
import warnings
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import meshcat
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
from meshcat.animation import Animation
from numpy.typing import ArrayLike, NDArray

from ftpin import indices
from ftpin.analysis import FailureResult, Report
from ftpin.dh import trans_x
from ftpin.errors import DynamicsUnavailableError, FtpinError
from ftpin.io.files import check_writable, write_text_atomic
from ftpin.physics import FreeFall, free_fall, holding_torques
from ftpin.tasks import Task
from ftpin.viz import geometry as geo
from ftpin.viz.browser import in_jupyter, open_url
from ftpin.viz.ellipsoids import ELLIPSOID_SIZE, EllipsoidPair, acceleration_pair, velocity_pair
from ftpin.viz.errors import VizWarning
from ftpin.viz.framing import Framing, camera_commands, default_direction, floor_grid, frame_points
from ftpin.viz.html import RecordingWindow, static_html
from ftpin.viz.motion import FreeSwing, SelfMotion, free_swing, self_motion
from ftpin.viz.request import (
    SceneOptions,
    analyse_scenario,
    check_scene_options,
    joint_list,
    one_analysis,
)
from ftpin.viz.summary import SceneSummary
from ftpin.viz.visuals import dae_object, load_visuals, rgb_int, visual_object

if TYPE_CHECKING:  # pragma: no cover
    from ftpin.arm import Arm
    from ftpin.viz.server import LocalMeshcatServer

__all__ = ["PARTS", "ROOT", "FailureScene", "node_name"]

FloatArray = NDArray[np.float64]

ROOT = "ftpin"
"""Top node of every object the scene draws (MeshCat path ``/meshcat/ftpin``)."""

PARTS: tuple[str, ...] = ("arm", "tool", "ellipsoids", "floor")
"""The scene's top-level parts (``/meshcat/ftpin/<part>``), each of which can be hidden."""

_SAFE = re.compile(r"[^A-Za-z0-9_.-]+")


def node_name(name: str) -> str:
    """``name`` as a MeshCat node name: runs of other characters than letters, digits,
    ``_``, ``.`` and ``-`` replaced by one ``_``."""
    return _SAFE.sub("_", name) or "_"


def _worst_entry(report: Report, f: int) -> tuple[int, tuple[str, ...], float, float]:
    """``(f, joints, rho, bound)`` of ``report``'s worst f-joint failure, for the panel."""
    if f not in report.worst_case:
        raise FtpinError(
            f"the report has no worst {f}-joint failure; analysed sizes: "
            f"{', '.join(str(k) for k in report.worst_case) or '(none)'}"
        )
    w = report.worst_case[f]
    return (f, tuple(w.joints), float(w.relative_manipulability), float(w.bound))


class FailureScene:
    """MeshCat scene of an arm with failed joints (see the module docstring).

    Example::

        scene = FailureScene(arm, q, locked=["joint2"], free=["joint3"])
        scene.save_html("f.html")   # self-contained, no server
        scene.show()                # live viewer on 127.0.0.1 (inline in Jupyter)

    Args:
        arm: The arm (:class:`ftpin.arm.Arm`).
        q: Configuration ``(n,)`` [rad | m]; default ``arm.q_ref``.
        locked: Joints locked by a brake (names or column indices).
        free: Joints free-swinging (passive, zero torque).
        task: Task for the indices and the self-motion (docs/theory.md §1); default
            ``arm.default_task``, as :func:`ftpin.analyze`.
        worst: Record the worst f-joint failure ``(f, joints, value, bound)`` in the panel
            (set by :meth:`worst_failure`).
        **options: Drawing options, see :meth:`from_report`.

    Raises:
        UnknownJointError: A joint that is not an arm joint (lists the arm's joints).
        FailureSetError: A joint both locked and free, or named twice.
        ConfigurationError: A bad configuration.
        DynamicsUnavailableError: ``dynamic=True`` for an arm without physical inertia.
        LimitError: A swing time or frame rate over :mod:`ftpin.limits`.
    """

    def __init__(
        self,
        arm: Arm,
        q: ArrayLike | None = None,
        *,
        locked: Iterable[str | int] | str | int = (),
        free: Iterable[str | int] | str | int = (),
        task: str | Sequence[str] | Task | None = None,
        worst: tuple[int, tuple[str, ...], float, float] | None = None,
        **options: Any,
    ) -> None:
        locked, free = joint_list(locked), joint_list(free)
        opts = check_scene_options(**options)
        report = analyse_scenario(arm, q, locked, free, task, bool(opts.dynamic))
        self._build(arm, report, report.scenario, locked, free, worst, opts)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_report(
        cls,
        report: Report,
        arm: Arm,
        *,
        scenario: FailureResult | None = None,
        worst: int | None = None,
        **options: Any,
    ) -> FailureScene:
        """The scene of an analysed scenario.

        Args:
            report: :func:`ftpin.analyze` of ``arm`` (its configuration and task are drawn).
            arm: The arm the report is of.
            scenario: The failure to draw, one of ``report.failures`` or
                ``report.scenario``; default ``report.scenario`` (no failure when ``None``).
            worst: Record ``report.worst_case[worst]`` in the panel.
            **options: Drawing options:

                * ``rotational`` -- draw the rotational ellipsoid instead of the translational.
                * ``dynamic`` -- also draw the acceleration ellipsoid J H^-1 (the report must
                  hold the inertia).
                * ``animate`` -- add the self-motion / free-swinging animation (default on).
                * ``self_motion_length`` -- joint-space path length each way [rad | m] (0.8).
                * ``swing_duration`` -- simulated time of the free-swinging joints [s] (2).
                * ``fps`` -- animation frame rate [1/s] (30).
                * ``palette`` -- colours (:class:`ftpin.viz.Palette`).
                * ``title`` -- page title; default the scenario's name.
                * ``recolour`` -- recolour primitive/STL/OBJ links: failed ones in their
                  failure colour, others neutral grey (default on).
                * ``autoplay`` -- start the animation when the page opens (default on).
                * ``arm_opacity`` -- opacity of the recolourable links, (0, 1].
                * ``marker_scale`` -- size of the joint rings relative to the default.
                * ``camera_direction`` -- world direction from the arm towards the camera;
                  default a side view normal to the plane the joints lie in.

        Raises:
            FtpinError: The report is of another arm, or ``worst`` was not analysed.
        """
        if tuple(report.joints) != tuple(arm.joint_names):
            raise FtpinError(
                f"the report is of joints {', '.join(report.joints)}, not of arm "
                f"{arm.name!r} ({', '.join(arm.joint_names)})"
            )
        opts = check_scene_options(**options)
        chosen = report.scenario if scenario is None else scenario
        wc = None if worst is None else _worst_entry(report, worst)
        self = cls.__new__(cls)
        L, F = (chosen.locked, chosen.free) if chosen is not None else ((), ())
        self._build(arm, report, chosen, L, F, wc, opts)
        return self

    @classmethod
    def worst_failure(
        cls,
        arm: Arm,
        q: ArrayLike | None = None,
        f: int = 1,
        *,
        task: str | Sequence[str] | Task | None = None,
        **options: Any,
    ) -> FailureScene:
        """The scene of the worst f-joint locked failure at q (minimum rho_S,
        docs/theory.md §2) for the task (default ``arm.default_task``).

        Raises:
            FailureSetError: f not in 1..n.
            FtpinError: The Jacobian is singular at q (no ranking).
        """
        opts = check_scene_options(**options)
        dyn = True if opts.dynamic else None
        report = one_analysis(arm, q, task=task, failures=f, dynamics=dyn)
        wc = report.worst_case[int(f)]
        if report.singular or np.isnan(wc.relative_manipulability):
            raise FtpinError(
                "the Jacobian is singular at this configuration: no failure "
                "ranking (relative manipulability undefined, docs/theory.md §2)"
            )
        self, sc = cls.__new__(cls), report.failure(locked=tuple(wc.joints))
        self._build(arm, report, sc, sc.locked, sc.free, _worst_entry(report, int(f)), opts)
        return self

    def _build(
        self,
        arm: Arm,
        report: Report,
        scenario: FailureResult | None,
        locked: Sequence[str | int],
        free: Sequence[str | int],
        worst: tuple[int, tuple[str, ...], float, float] | None,
        options: SceneOptions,
    ) -> None:
        self.arm, self.report, self.scenario, self.options = arm, report, scenario, options
        self.gravity = options.gravity
        self.free_fall: FreeFall | None = None
        self.palette = options.palette or geo.Palette()
        self.q: FloatArray = np.array(report.q, dtype=float)
        self.locked_idx = tuple(sorted(int(i) for i in arm.joint_indices(locked)))
        self.free_idx = tuple(sorted(int(i) for i in arm.joint_indices(free)))
        self.task = Task.parse(report.task)
        if options.dynamic:
            arm.require_dynamics()
            if report.inertia is None:
                raise DynamicsUnavailableError(
                    "the report holds no inertia: analyse with dynamics=True to draw the "
                    "acceleration ellipsoid"
                )
        self.fps = float(options.fps)
        self.window = RecordingWindow()
        self.visualizer = meshcat.Visualizer(window=self.window)
        self.self_motion: SelfMotion | None = None
        self.free_swing: FreeSwing | None = None
        self.swing_start: float = 0.0
        self._data = arm.model.createData()
        loaded = load_visuals(arm)
        self.visuals = list(loaded.visuals)
        self._visual_roots = (loaded.roots, loaded.limit)
        self.problems: list[str] = list(loaded.problems)
        self.animation_q: FloatArray = np.array([self.q])
        sm_text, swing_text = "none (animate=False)", ""
        if options.animate:
            sm_text, swing_text = self._motions(options.self_motion_length, options.swing_duration)
        self.framing = self._frame()
        self._reach = self._characteristic_length()
        self._draw_arm()
        self._draw_markers()
        scales = self._draw_ellipsoids()
        self._draw_floor()
        self._animate()
        self.summary = self._summarise(worst, scales, sm_text, swing_text)
        self.title = options.title or self.summary.title
        for msg in self.problems:
            warnings.warn(msg, VizWarning, stacklevel=3)

    @property
    def locked(self) -> tuple[str, ...]:
        """Names of the locked joints."""
        return tuple(self.arm.joint_names[i] for i in self.locked_idx)

    @property
    def free(self) -> tuple[str, ...]:
        """Names of the free-swinging joints."""
        return tuple(self.arm.joint_names[i] for i in self.free_idx)

    @property
    def failed_idx(self) -> tuple[int, ...]:
        """Column indices of all failed joints (locked and free)."""
        return tuple(sorted(self.locked_idx + self.free_idx))

    @property
    def commands(self) -> list[dict[str, Any]]:
        """The MeshCat commands of the scene, lowered, in order."""
        return self.window.commands

    def object_paths(self) -> list[str]:
        """Paths of every object the scene sets (``set_object`` commands), in order."""
        return [c["path"] for c in self.commands if c["type"] == "set_object"]

    def animation(self) -> dict[str, Any] | None:
        """The ``set_animation`` command, or ``None`` when nothing moves."""
        anims = [c for c in self.commands if c["type"] == "set_animation"]
        return anims[-1] if anims else None

    # ------------------------------------------------------------------ helpers
    def _v(self, *parts: str) -> Any:
        return self.visualizer["/".join((ROOT, *parts))]

    def joint_placements(self, q: FloatArray) -> list[FloatArray]:
        """World placements (4 x 4) of every joint of ``arm.model`` at ``q`` [m]."""
        pin.forwardKinematics(self.arm.model, self._data, self.arm.to_pinocchio(q))
        return [self._data.oMi[j].homogeneous.copy() for j in range(self.arm.model.njoints)]

    def tool_placement(self, q: FloatArray) -> FloatArray:
        """World placement (4 x 4) of the tool frame at ``q`` [m]."""
        return np.asarray(self.arm.tip_placement(q).homogeneous, dtype=float)

    def _points(self, q: FloatArray) -> FloatArray:
        """Joint origins, tool and the corners of every link's bounding box at q [m]."""
        oMi = self.joint_placements(q)
        pts = [T[:3, 3] for T in oMi] + [self.tool_placement(q)[:3, 3]]
        for vis in self.visuals:
            T = oMi[vis.joint] @ vis.placement
            pts.extend(T[:3, :3] @ c + T[:3, 3] for c in vis.corners())
        return np.array(pts)

    def _frame(self) -> Framing:
        frames = self.animation_q
        step = max(1, len(frames) // 60)  # the box over the animation, from <= 60 poses
        pts = np.concatenate([self._points(qk) for qk in [*frames[::step], frames[-1]]])
        return frame_points(pts, self.camera_direction())

    def _chain(self) -> list[FloatArray]:
        """The joint origins and the tool at q [m], base to tool."""
        oMi = self.joint_placements(self.q)
        return [T[:3, 3] for T in oMi[1:]] + [self.tool_placement(self.q)[:3, 3]]

    def _characteristic_length(self) -> float:
        """Size of the arm [m]: its joint-to-tool path length, capped by 1.5 times the largest
        side of its bounding box at q (a folded arm's path overstates its size)."""
        path = self._chain()
        length = float(sum(np.linalg.norm(b - a) for a, b in itertools.pairwise(path)))
        span = float(np.max(np.ptp(self._points(self.q), axis=0)))
        return float(np.clip(max(min(length, 1.5 * span), span), 0.2, 20.0))

    @property
    def marker_radius(self) -> float:
        """Radius of the joint rings [m]."""
        return 0.07 * self._reach * self.options.marker_scale

    def camera_direction(self) -> FloatArray:
        """Unit vector from the camera target towards the camera (world axes)."""
        if self.options.camera_direction is not None:
            return self.options.camera_direction
        return default_direction(self._chain())

    def joint_path(self, joint_id: int) -> str:
        """MeshCat path of the node that carries Pinocchio joint ``joint_id``'s frame (0: the
        base); it moves with the arm in the animation."""
        return f"{ROOT}/arm/{self._joint_node(int(joint_id))}"

    def _joint_node(self, jid: int) -> str:
        return "base" if jid == 0 else f"j{jid:02d}_{node_name(self.arm.model.names[jid])}"

    def _set_mesh(
        self, path: tuple[str, ...], mesh: geo.TriMesh, colour: int, T: FloatArray
    ) -> None:
        mat = mg.MeshPhongMaterial(color=colour, transparent=False, opacity=1.0)
        node = self._v(*path)
        node.set_object(mg.TriangularMeshGeometry(mesh.vertices, mesh.faces), mat)
        node.set_transform(np.asarray(T, dtype=float))

    # ------------------------------------------------------------------ 1. the arm
    def _draw_arm(self) -> None:
        p, jid = self.palette, self.arm.model.getJointId
        colours = [(i, p.locked) for i in self.locked_idx] + [(i, p.free) for i in self.free_idx]
        failure_colour = {jid(self.arm.joint_names[i]): c for i, c in colours}
        roots, limit = self._visual_roots
        oMi = self.joint_placements(self.q)
        for jid in range(self.arm.model.njoints):
            self._v("arm", self._joint_node(jid)).set_transform(oMi[jid])
        for k, vis in enumerate(self.visuals):
            node = self._v(
                "arm", self._joint_node(vis.joint), f"visual{k:02d}_{node_name(vis.name)}"
            )
            if vis.kind == "dae":
                obj = dae_object(vis, roots, limit)
                self.window.send_lowered(
                    {"type": "set_object", "path": node.path.lower(), "object": obj}
                )
                node.set_transform(vis.placement)
                continue
            colour = rgb_int(vis.rgba)
            if self.options.recolour:  # failure colours must mean failure only: others go neutral
                colour = failure_colour.get(vis.joint, p.working)
            opacity = vis.rgba[3] * self.options.arm_opacity
            material = mg.MeshPhongMaterial(
                color=colour, transparent=opacity < 1.0, opacity=opacity
            )
            node.set_object(visual_object(vis), material)
            node.set_transform(vis.placement)

    # ------------------------------------------------------------------ 2. markers
    def joint_frame(self, jid: int) -> FloatArray:
        """A frame (4 x 4) whose +Z is the axis of Pinocchio joint ``jid``, in that joint's
        frame."""
        pin.forwardKinematics(self.arm.model, self._data, self.arm.to_pinocchio(self.q))
        S = np.asarray(self._data.joints[jid].S).reshape(6, -1)[:, 0]
        return geo.frame_from_z(S[3:] if np.linalg.norm(S[3:]) > 1e-9 else S[:3])

    def _draw_markers(self) -> None:
        p = self.palette
        for i, name in enumerate(self.arm.joint_names):
            jid = int(self.arm.model.getJointId(name))
            # a ring must clear the link drawn around the joint (primitive radii are known)
            link_r = max(
                (
                    v.params[0]
                    for v in self.visuals
                    if v.joint == jid and v.kind in ("cylinder", "capsule", "sphere")
                ),
                default=0.0,
            )
            R = max(self.marker_radius, 1.5 * link_r * self.options.marker_scale)
            tube = 0.12 * R
            frame = self.joint_frame(jid)
            base = ("arm", self._joint_node(jid), "marker")
            if i in self.locked_idx:
                self._set_mesh((*base, "locked_ring"), geo.torus(R, tube), p.locked, frame)
                T = frame @ trans_x(1.9 * R)
                self._set_mesh((*base, "locked_padlock"), geo.padlock(0.9 * R), p.locked, T)
            elif i in self.free_idx:
                self._set_mesh((*base, "free_ring"), geo.torus(R, 0.5 * tube), p.free, frame)
                arrow = geo.swing_arrow(1.35 * R, tube)
                self._set_mesh((*base, "free_arrow"), arrow, p.free, frame)
            else:
                ring = geo.torus(0.9 * R, 0.35 * tube)
                self._set_mesh((*base, "working_ring"), ring, p.working, frame)
        self._v("tool").set_object(
            mg.Sphere(0.012 * self._reach), mg.MeshPhongMaterial(color=p.tool)
        )
        self._v("tool").set_transform(self.tool_placement(self.q))

    # ------------------------------------------------------------------ 3. ellipsoids
    def _draw_ellipsoids(self) -> tuple[float, float | None]:
        rows = slice(3, 6) if self.options.rotational else slice(0, 3)
        J = self.arm.jacobian(self.q, "spatial")
        active = [i for i in range(self.arm.n) if i not in self.failed_idx]
        tool = self.tool_placement(self.q)[:3, 3]
        size = ELLIPSOID_SIZE * self._reach
        floor = 0.004 * self._reach
        p = self.palette

        def draw(pair: EllipsoidPair, names: tuple[str, str], colours: tuple[int, int]) -> None:
            for name, M, colour, opacity in (
                (names[0], pair.before, colours[0], 0.16),
                (names[1], pair.after, colours[1], 0.32),
            ):
                radii, U = geo.ellipsoid_axes(M)
                T = np.eye(4)
                T[:3, :3], T[:3, 3] = U, tool
                mat = mg.MeshLambertMaterial(
                    color=colour, transparent=True, opacity=opacity, depthWrite=False
                )
                node = self._v("ellipsoids", name)
                node.set_object(mg.Ellipsoid(np.maximum(radii * pair.scale, floor).tolist()), mat)
                node.set_transform(T)

        vel = velocity_pair(J, rows, active, size)
        draw(vel, ("velocity_before", "velocity_after"), (p.velocity_before, p.velocity_after))
        if not self.options.dynamic or self.report.inertia is None:
            return vel.scale, None
        H = np.asarray(self.report.inertia, dtype=float)
        acc = acceleration_pair(J, H, rows, self.locked_idx, active, 0.8 * size)
        names = ("acceleration_before", "acceleration_after")
        draw(acc, names, (p.acceleration_before, p.acceleration_after))
        return vel.scale, acc.scale

    # ------------------------------------------------------------------ 4. floor
    def _draw_floor(self) -> None:
        vertices, _ = floor_grid(self.framing)
        geometry = mg.LineSegments(
            mg.PointsGeometry(vertices), mg.LineBasicMaterial(color=self.palette.floor)
        )
        self._v("floor").set_object(geometry)

    # ------------------------------------------------------------------ 5. animation
    def _motions(self, length: float, duration: float) -> tuple[str, str]:
        frames: list[FloatArray] = []
        sm = self_motion(
            self.arm, self.q, self.failed_idx, task=self.task, length=length, fps=self.fps
        )
        self.self_motion = sm
        if sm.possible:
            frames.extend(sm.q)
            sm_text = (
                f"0-{sm.duration:.1f} s self-motion of the working joints with the "
                f"tool held still ({self.task.name} task, null space of dimension "
                f"{sm.redundancy}; failed joints fixed)"
            )
            if sm.note:
                sm_text += f" [{sm.note}]"
        else:
            sm_text = sm.note if sm.note.startswith("no ") else f"no self-motion ({sm.note})"
        swing_text = ""
        if self.free_idx:
            if not self.arm.has_dynamics:
                swing_text = f"no free-swinging simulation: {self.arm.dynamics_problem}"
            elif self.gravity is not None:
                swing_text = self._fall(frames, duration)
            else:
                fs = free_swing(self.arm, self.q, self.free_idx, duration=duration, fps=self.fps)
                self.free_swing = fs
                self.swing_start = len(frames) / self.fps
                frames.extend(fs.q)
                t0 = self.swing_start
                swing_text = (
                    f"{t0:.1f}-{t0 + fs.duration:.1f} s "
                    f"{', '.join(self.free)} swinging freely under gravity, other "
                    f"joints held (Pinocchio ABA, RK4)"
                )
                if fs.stops:
                    swing_text += f"; stopped at a joint limit: {', '.join(fs.stops)}"
        if len(frames) > 1:
            self.animation_q = np.array(frames)
        return sm_text, swing_text

    def _fall(self, frames: list[FloatArray], duration: float) -> str:
        """The free fall under :attr:`gravity` (``ftpin.physics.free_fall``: the healthy joints
        keep their holding torques, the locked ones their brakes), its frames appended."""
        substeps = 40
        h = 1 / (self.fps * substeps)
        L, F = self.locked_idx, self.free_idx
        fall = free_fall(self.arm, self.q, F, self.gravity, locked=L, distance=math.inf,
                         horizon=duration, step=h)  # fmt: skip
        self.free_fall = fall
        self.swing_start = t0 = len(frames) / self.fps
        shown = fall.q[::substeps]
        frames.extend(shown)
        g = ", ".join(f"{v:g}" for v in self.gravity)  # type: ignore[union-attr]
        text = (
            f"{t0:.1f}-{t0 + (len(shown) - 1) / self.fps:.1f} s free fall under gravity ({g}) "
            f"m/s^2: {', '.join(self.free)} swinging freely, the healthy joints keeping their "
            "holding torques (Pinocchio ABA, RK4)"
        )
        return text + (f"; stopped at the {fall.stop}" if fall.stop != "horizon" else "")

    def _holding_lines(self) -> tuple[str, ...]:
        """Holding torque and margin per joint under :attr:`gravity` (docs/theory.md §9.1)."""
        if self.gravity is None or not self.arm.has_dynamics:
            return ()
        h = holding_torques(self.arm, self.q, self.locked_idx, self.gravity)
        parts = [
            f"{name} {h.torque[k]:.3g}/{h.effort[k]:.3g}" + (" (brake)" if k in h.locked else "")
            for k, name in enumerate(self.arm.joint_names)
        ]
        verdict = "hold" if h.holds else "cannot hold"
        return (
            "holding torque / effort limit per joint [N m | N]: " + ", ".join(parts),
            f"holding margin mu = min over the healthy joints of 1 - |tau|/tau_max = "
            f"{float(h.holding_margin):.3g}: they {verdict} the arm at rest",
        )

    def _animate(self) -> None:
        if len(self.animation_q) < 2:
            return
        anim = Animation(default_framerate=self.fps)
        for k, qk in enumerate(self.animation_q):
            oMi = self.joint_placements(qk)
            with anim.at_frame(self.visualizer, k) as frame:
                for jid in range(1, self.arm.model.njoints):
                    frame[ROOT]["arm"][self._joint_node(jid)].set_transform(oMi[jid])
                frame[ROOT]["tool"].set_transform(self.tool_placement(qk))
        self.visualizer.set_animation(anim, play=bool(self.options.autoplay), repetitions=10000)

    # ------------------------------------------------------------------ 6. summary
    def _summarise(
        self,
        worst: tuple[int, tuple[str, ...], float, float] | None,
        scales: tuple[float, float | None],
        sm_text: str,
        swing_text: str,
    ) -> SceneSummary:
        rep, sc = self.report, self.scenario
        S = list(self.failed_idx)
        w = float(rep.manipulability)
        if sc is not None and sc.relative_manipulability is not None:
            w_after = float(sc.reduced_manipulability or 0.0)
            rho = float(sc.relative_manipulability)
        elif S:  # free joints: the kinematic indices of the lost columns L u F (4.3, 4.4)
            w_after = float(indices.reduced_manipulability(rep.jacobian, S))
            rho = float(indices.relative_manipulability(rep.jacobian, S))
        else:
            w_after, rho = w, (float("nan") if rep.singular else 1.0)
        d = rep.dynamic_manipulability
        d_after: float | None = d
        d_rel: float | None = None if d is None else (1.0 if d else float("nan"))
        if sc is not None and d is not None:
            values = (sc.dynamic_locked, sc.dynamic_free, sc.dynamic_mixed)
            d_after = next((float(v) for v in values if v is not None), None)
            d_rel = None if sc.relative_dynamic is None else float(sc.relative_dynamic)
        notes = list(self.problems)
        if d is None:
            notes.append(f"dynamic indices unavailable: {self.arm.dynamics_problem}")
        kinds = tuple(t == "prismatic" for t in self.arm.joint_types)
        return SceneSummary(
            robot=str(rep.robot),
            tip=rep.tip,
            task=rep.task,
            m=rep.m,
            n=rep.n,
            joint_names=tuple(rep.joints),
            q=tuple(self.q.tolist()),
            locked=self.locked,
            free=self.free,
            manipulability=w,
            manipulability_after=w_after,
            relative_manipulability=rho,
            worst=worst,
            dynamic=None if d is None else float(d),
            dynamic_after=d_after,
            relative_dynamic=d_rel,
            velocity_scale=scales[0],
            acceleration_scale=scales[1],
            ellipsoid="rotational" if self.options.rotational else "translational",
            self_motion=sm_text,
            swing=swing_text,
            notes=tuple(notes),
            prismatic=kinds,
            floor=self.framing.floor,
            physics=self._holding_lines(),
        )

    # ------------------------------------------------------------------ output
    def camera_target(self) -> FloatArray:
        """World point the camera looks at and orbits: the centre of the arm's bounding box
        over the animation [m]."""
        return self.framing.center

    def all_commands(self, *, hidden: Sequence[str] = ()) -> list[dict[str, Any]]:
        """The scene's commands plus the camera placement.

        Args:
            hidden: Parts (:data:`PARTS`) to leave hidden.

        Raises:
            FtpinError: An unknown part.
        """
        bad = [h for h in hidden if h not in PARTS]
        if bad or isinstance(hidden, str):
            raise FtpinError(f"hidden must name parts among {', '.join(PARTS)}; got {hidden!r}")
        hide = [
            {"type": "set_property", "path": f"/meshcat/{ROOT}/{h}", "property": "visible",
             "value": False}
            for h in hidden
        ]  # fmt: skip
        return [*self.commands, *camera_commands(self.framing), *hide]

    def to_html(self, *, panel: str = "open", hidden: Sequence[str] = ()) -> str:
        """The scene as one self-contained HTML page (no server, no network requests).

        Args:
            panel: ``"open"``, ``"collapsed"`` (title only, click to expand) or ``"none"``.
            hidden: Parts (:data:`PARTS`) to leave hidden.
        """
        if panel not in ("open", "collapsed", "none"):
            raise FtpinError(f"panel must be 'open', 'collapsed' or 'none'; got {panel!r}")
        html = (
            ""
            if panel == "none"
            else self.summary.to_html(self.palette, collapsed=panel == "collapsed")
        )
        return static_html(
            self.all_commands(hidden=hidden),
            title=self.title,
            panel_html=html,
            camera_target=self.camera_target().tolist(),
            frame_box=(self.framing.corners(), self.framing.direction),
        )

    def save_html(
        self,
        path: str | os.PathLike[str],
        *,
        force: bool = False,
        panel: str = "open",
        hidden: Sequence[str] = (),
    ) -> Path:
        """Write :meth:`to_html` to ``path`` atomically.

        Raises:
            OutputExistsError: ``path`` exists and ``force`` is false.
            FtpinError: The folder is missing or not writable, or ``path`` is a folder.
        """
        check_writable(path, force=force)
        return write_text_atomic(path, self.to_html(panel=panel, hidden=hidden), force=force)

    def send_to(self, server: LocalMeshcatServer) -> None:
        """Replay the scene into a running live server (replacing its ``/meshcat/ftpin``)."""
        server.send_lowered({"type": "delete", "path": f"/meshcat/{ROOT}"})
        server.send_commands(self.all_commands())
        server.set_panel(self.summary.to_html(self.palette), self.camera_target())

    def show(self, *, mode: str = "auto", open_browser: bool = False) -> Any:
        """Show the scene.

        Args:
            mode: ``"inline"`` (a static copy in a Jupyter cell), ``"live"`` (a MeshCat server
                on 127.0.0.1; the URL is printed), or ``"auto"``: inline inside Jupyter, live
                elsewhere.
            open_browser: Live mode: also try to open the URL in a web browser.

        Returns:
            An ``IPython.display.HTML`` (inline) or the running
            :class:`ftpin.viz.server.LocalMeshcatServer` (live; call ``stop()`` when done).
        """
        if mode not in ("auto", "inline", "live"):
            raise FtpinError(f"show mode must be 'auto', 'inline' or 'live'; got {mode!r}")
        if mode == "inline" or (mode == "auto" and in_jupyter()):
            try:
                from IPython.display import HTML
            except ImportError:
                raise FtpinError(
                    "show(mode='inline') needs IPython (pip install ipython); use "
                    "save_html(path) for a file or show(mode='live') for a live viewer"
                ) from None
            return HTML(self._iframe())
        from ftpin.viz.server import LocalMeshcatServer

        server = LocalMeshcatServer()
        try:
            self.send_to(server)
        except BaseException:
            server.stop()
            raise
        print(
            f"ftpin: live view of {self.title} at {server.web_url} (listening on 127.0.0.1 only)",
            flush=True,
        )
        if open_browser:
            open_url(server.web_url)
        return server

    def _iframe(self, height: int = 520) -> str:
        doc = self.to_html().replace("&", "&amp;").replace('"', "&quot;")
        return (
            f'<div style="height:{height}px;width:100%;resize:both;overflow:hidden">'
            f'<iframe srcdoc="{doc}" style="width:100%;height:100%;border:none">'
            f"</iframe></div>"
        )

    def _repr_html_(self) -> str:
        return self._iframe()

    def __repr__(self) -> str:
        return f"FailureScene({self.title!r}, {len(self.commands)} commands)"
