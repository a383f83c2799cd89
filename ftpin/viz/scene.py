"""A MeshCat view of one failure scenario: the arm, its failed joints, ellipsoids, motions.

:class:`FailureScene` builds the whole scene once, as a list of MeshCat commands, from:

1. the arm drawn at q from its URDF visuals (meshes resolved by
   :func:`ftpin.io.urdf.meshes.sanitize_mesh_paths`: meshes that escape their package or the
   URDF's folder are left out, with a warning);
2. markers on the failed joints -- locked joints red with a ring and a padlock, free-swinging
   joints amber with a rotation arrow, working joints a thin grey ring; primitive and STL
   link geometry of failed joints is recoloured too (DAE meshes cannot be, SPEC §7, so the
   rings are what marks them);
3. the manipulability ellipsoid {J_v qd : |qd| <= 1} at the tool before and after the failure
   (rotational on request), and optionally the acceleration ellipsoid {J H^-1 tau : |tau| <= 1}
   (after the failure: J_R (H_RR)^-1 restricted to the working joints, SPEC §3);
4. an animation of the self-motion that is still possible (tool held still) followed by the
   free-swinging joints falling under gravity (:mod:`ftpin.viz.motion`);
5. a panel naming the scenario and its indices.

The commands can be replayed into a live viewer on 127.0.0.1 (:meth:`FailureScene.show`) or
packed into one self-contained HTML file (:meth:`FailureScene.save_html`).
"""

from __future__ import annotations

import html as _html
import os
import re
import sys
import uuid
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import meshcat
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
from meshcat.animation import Animation
from numpy.typing import ArrayLike, NDArray

from ftpin import indices
from ftpin.errors import FailureSetError, FtpinError, FtpinWarning
from ftpin.io.files import check_writable, write_text_atomic
from ftpin.io.urdf.meshes import allowed_roots
from ftpin.tasks import Task
from ftpin.viz import geometry as geo
from ftpin.viz.html import RecordingWindow, static_html
from ftpin.viz.motion import FreeSwing, SelfMotion, free_swing, joint_set, self_motion

if TYPE_CHECKING:  # pragma: no cover
    from ftpin.arm import Arm
    from ftpin.viz.server import LocalMeshcatServer

__all__ = [
    "ROOT",
    "FailureScene",
    "SceneSummary",
    "VizWarning",
    "has_display",
    "load_visuals",
    "open_url",
]

FloatArray = NDArray[np.float64]

ROOT = "ftpin"
"""Top node of every object the scene draws (MeshCat path ``/meshcat/ftpin``)."""

_SAFE = re.compile(r"[^A-Za-z0-9_.-]+")


class VizWarning(FtpinWarning):
    """Something of the arm could not be drawn (a refused or unreadable mesh)."""


def _node(name: str) -> str:
    return _SAFE.sub("_", name) or "_"


def _floats(values: Iterable[Any]) -> list[float]:
    return [float(v) for v in values]


def _matrix(T: ArrayLike) -> FloatArray:
    return np.asarray(T, dtype=float)


# ---------------------------------------------------------------------------- visuals
@dataclass(frozen=True)
class _Visual:
    name: str
    joint: int  # parent joint id in arm.model
    placement: FloatArray  # 4x4, relative to the joint frame
    kind: str  # box sphere cylinder capsule cone stl obj dae
    params: tuple[float, ...]
    path: Path | None
    scale: tuple[float, float, float]
    rgba: tuple[float, float, float, float]
    has_material: bool

    @property
    def recolourable(self) -> bool:
        return self.kind != "dae"


def _loads_as_mesh(path: str) -> bool:
    """Whether Pinocchio (assimp) can load the mesh file ``path`` on its own."""
    from lxml import etree

    robot = etree.Element("robot", name="probe")
    link = etree.SubElement(robot, "link", name="probe")
    geometry = etree.SubElement(etree.SubElement(link, "visual"), "geometry")
    etree.SubElement(geometry, "mesh", filename=path)
    xml = etree.tostring(robot, encoding="unicode")
    try:
        pin.buildGeomFromUrdfString(pin.buildModelFromXML(xml), xml, pin.GeometryType.VISUAL)
    except Exception:
        return False
    return True


def _drop_unreadable_meshes(xml: str) -> tuple[str, list[str]]:
    """Remove the ``<visual>`` elements whose (checked, absolute) mesh file does not load."""
    from lxml import etree

    from ftpin.io.urdf.check import parse_xml_safely, xml_children

    root = parse_xml_safely(xml)
    loads: dict[str, bool] = {}
    problems: list[str] = []
    for link in xml_children(root, "link"):
        for holder in xml_children(link, "visual"):
            for mesh in (
                m for g in xml_children(holder, "geometry") for m in xml_children(g, "mesh")
            ):
                path = mesh.get("filename") or ""
                if path not in loads:
                    loads[path] = _loads_as_mesh(path)
                    if not loads[path]:
                        problems.append(f"mesh left out: {path} could not be read as a mesh")
                if not loads[path]:
                    link.remove(holder)
                    break
    return etree.tostring(root, encoding="unicode"), problems


def load_visuals(arm: Arm) -> tuple[list[Any], list[str]]:
    """The arm's visual geometry, attached to the joints of ``arm.model``.

    Mesh files are resolved safely (:func:`ftpin.io.urdf.meshes.sanitize_mesh_paths`): a
    visual whose mesh is missing, refused (escapes its package or the URDF's folder) or
    unreadable is left out and reported.

    Returns:
        ``(visuals, problems)``: internal visual records, and one message per visual left out.
    """
    from ftpin.io.urdf.meshes import sanitize_mesh_paths

    urdf_dir = Path(arm.urdf_path).parent if arm.urdf_path is not None else None
    xml, refused = sanitize_mesh_paths(
        arm.urdf_xml,
        urdf_dir=urdf_dir,
        package_dirs=arm.package_dirs,
        source=str(arm.urdf_path or "<string>"),
        kinds=("visual",),
    )
    problems = list(dict.fromkeys(f"mesh left out: {r.refused_reason}" for r in refused))
    try:
        gm = pin.buildGeomFromUrdfString(arm.model, xml, pin.GeometryType.VISUAL)
    except Exception:  # pinocchio reports mesh trouble as a generic error: find the culprits
        xml, unreadable = _drop_unreadable_meshes(xml)
        problems.extend(unreadable)
        try:
            gm = pin.buildGeomFromUrdfString(arm.model, xml, pin.GeometryType.VISUAL)
        except Exception as exc:
            return [], [*problems, f"visual geometry could not be loaded: {exc}"]
    out: list[_Visual] = []
    for obj in gm.geometryObjects:
        g = obj.geometry
        kind = type(g).__name__
        params: tuple[float, ...] = ()
        path: Path | None = None
        if kind == "Box":
            params = tuple(_floats(2.0 * np.asarray(g.halfSide)))
            kind = "box"
        elif kind == "Sphere":
            params, kind = (float(g.radius),), "sphere"
        elif kind in ("Cylinder", "Capsule", "Cone"):
            params, kind = (float(g.radius), 2.0 * float(g.halfLength)), kind.lower()
        elif obj.meshPath:
            path = Path(obj.meshPath)
            kind = path.suffix.lower().lstrip(".")
            if kind not in ("stl", "obj", "dae"):
                problems.append(
                    f"{obj.name}: mesh format {path.suffix!r} is not supported (STL, OBJ, DAE)"
                )
                continue
        else:
            problems.append(f"{obj.name}: geometry type {kind} is not supported")
            continue
        out.append(
            _Visual(
                name=obj.name,
                joint=int(obj.parentJoint),
                placement=obj.placement.homogeneous,
                kind=kind,
                params=params,
                path=path,
                scale=tuple(_floats(obj.meshScale)),  # type: ignore[arg-type]
                rgba=tuple(_floats(obj.meshColor)),  # type: ignore[arg-type]
                has_material=bool(obj.overrideMaterial),
            )
        )
    return out, problems


_BLANK_PNG = (
    "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42"
    "mP8/5+hHgAHggJ/PchI7wAAAABJRU5ErkJggg=="
)


def _dae_resources(path: Path, text: str, roots: Sequence[Path]) -> dict[str, str]:
    """Texture images of a Collada file as data URIs: only image files (by name and content)
    inside the allowed roots, every other reference a blank image."""
    import base64
    import mimetypes

    from ftpin.io.urdf.meshes import resolve_inside

    out: dict[str, str] = {}
    for ref in re.findall(r"<init_from>\s*([^<\s]+)\s*</init_from>", text):
        if ref.startswith("#"):
            continue
        image = Path(ref) if Path(ref).is_absolute() else path.parent / ref
        found = resolve_inside(ref, image, roots, "the allowed folders").path  # symlinks followed
        mime = (mimetypes.guess_type(str(found))[0] or "") if found is not None else ""
        if found is not None and mime.startswith("image/") and _is_image(found):
            out[ref] = f"data:{mime};base64,{base64.b64encode(found.read_bytes()).decode()}"
        else:  # only images are embedded: the page must not carry any other file away
            out[ref] = _BLANK_PNG
    return out


_IMAGE_SIGNATURES = (
    b"\x89PNG\r\n\x1a\n",
    b"\xff\xd8\xff",  # JPEG
    b"GIF87a",
    b"GIF89a",
    b"BM",
    b"II*\x00",  # TIFF
    b"MM\x00*",
)


def _is_image(path: Path) -> bool:
    """Whether the file starts like a PNG, JPEG, GIF, BMP, TIFF or WebP image."""
    try:
        with path.open("rb") as fh:
            head = fh.read(12)
    except OSError:
        return False
    return head.startswith(_IMAGE_SIGNATURES) or (head[:4] == b"RIFF" and head[8:12] == b"WEBP")


# ---------------------------------------------------------------------------- summary
@dataclass(frozen=True)
class SceneSummary:
    """What the scene shows, in numbers (all computed at the scene's configuration).

    Attributes:
        robot: Robot name.
        tip: Tool frame.
        task: Task name.
        m: Task rows.
        n: Arm joints.
        joint_names: The arm's joints.
        q: Configuration [rad | m].
        locked: Locked joint names.
        free: Free-swinging joint names.
        manipulability: w(J) of the intact arm (SPEC §2, 4.1) in task units.
        manipulability_after: w of the working columns (4.3), 0 when fewer than m remain.
        relative_manipulability: rho_S over the failed set S = L u F (4.4); 1 without failures;
            ``nan`` when J is singular.
        worst: ``(f, joint names, value, bound)`` of the worst f-joint failure if asked.
        dynamic: d = w(J H^-1) (4.8), or ``None`` without dynamics.
        dynamic_after: Physical failed-joint dynamic index (SPEC §3 erratum), or ``None``.
        relative_dynamic: dynamic_after / dynamic, or ``None``.
        velocity_scale: Display length per unit of the velocity ellipsoid [m per m/s or
            m per rad/s].
        acceleration_scale: Display length per unit of the acceleration ellipsoid, or ``None``.
        ellipsoid: ``"translational"`` or ``"rotational"``.
        self_motion: Description of the self-motion animation.
        swing: Description of the free-swinging animation.
        notes: Other remarks (meshes left out, dynamics unavailable, ...).
    """

    robot: str
    tip: str
    task: str
    m: int
    n: int
    joint_names: tuple[str, ...]
    q: tuple[float, ...]
    locked: tuple[str, ...]
    free: tuple[str, ...]
    manipulability: float
    manipulability_after: float
    relative_manipulability: float
    worst: tuple[int, tuple[str, ...], float, float] | None
    dynamic: float | None
    dynamic_after: float | None
    relative_dynamic: float | None
    velocity_scale: float
    acceleration_scale: float | None
    ellipsoid: str
    self_motion: str
    swing: str
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def title(self) -> str:
        """One line naming the scenario."""
        parts = []
        if self.locked:
            parts.append("locked " + ", ".join(self.locked))
        if self.free:
            parts.append("free-swinging " + ", ".join(self.free))
        return f"{self.robot}: " + ("; ".join(parts) if parts else "no failure")

    def lines(self) -> list[str]:
        """The panel as plain text lines."""

        def num(x: float | None) -> str:
            if x is None:
                return "n/a"
            return "singular" if np.isnan(x) else f"{x:.6g}"

        out = [
            self.title,
            f"tool {self.tip}, task {self.task} (m={self.m}, n={self.n})",
            "q [deg] = " + ", ".join(f"{np.degrees(v):.1f}" for v in self.q),
            f"manipulability w = {num(self.manipulability)}, after failure "
            f"{num(self.manipulability_after)}, relative manipulability rho = "
            f"{num(self.relative_manipulability)}",
        ]
        if self.worst is not None:
            f, names, value, bound = self.worst
            out.append(
                f"worst {f}-joint failure: {', '.join(names)} with rho = {num(value)} "
                f"(bound sqrt(C(r,f)/C(n,f)) = {bound:.6g})"
            )
        if self.dynamic is not None:
            out.append(
                f"dynamic manipulability d = w(J H^-1) = {num(self.dynamic)}, after "
                f"failure {num(self.dynamic_after)}, relative "
                f"{num(self.relative_dynamic)}"
            )
        out.append(
            f"{self.ellipsoid} velocity ellipsoid: blue intact, purple after failure "
            f"(drawn at {self.velocity_scale:.3g} m per unit)"
        )
        if self.acceleration_scale is not None:
            out.append(
                f"acceleration ellipsoid J H^-1: teal intact, magenta after failure "
                f"(drawn at {self.acceleration_scale:.3g} m per unit)"
            )
        out.append("animation: " + self.self_motion)
        if self.swing:
            out.append("then: " + self.swing)
        out.extend(self.notes)
        return out

    def to_text(self) -> str:
        """The panel as plain text."""
        return "\n".join(self.lines())

    def to_html(self, palette: geo.Palette | None = None, *, collapsed: bool = False) -> str:
        """The panel as an HTML fragment with colour swatches (a ``<details>`` element)."""
        p = palette or geo.Palette()

        def sw(colour: int) -> str:
            return f'<span class="sw" style="background:{p.css(colour)}"></span>'

        e = _html.escape
        lines = self.lines()
        legend = (
            f"{sw(p.locked)}locked {sw(p.free)}free-swinging {sw(p.working)}working "
            f"&nbsp; ellipsoids {sw(p.velocity_before)}intact "
            f"{sw(p.velocity_after)}after failure"
        )
        if self.acceleration_scale is not None:
            legend += (
                f" &nbsp; acceleration {sw(p.acceleration_before)}intact "
                f"{sw(p.acceleration_after)}after"
            )
        state = "" if collapsed else " open"
        rows = [f"<details{state}><summary>{e(lines[0])}</summary>", f"<div>{legend}</div>"]
        rows.extend(f"<div>{e(line)}</div>" for line in lines[1:])
        rows.append("</details>")
        return "\n".join(rows)


# ---------------------------------------------------------------------------- the scene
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
        task: Task for the indices and the self-motion (SPEC §1); default
            ``arm.default_task`` (``"spatial"``, or the task a designed arm was made for),
            as :func:`ftpin.analyze`.
        rotational: Draw the rotational (angular-velocity) ellipsoid instead of the
            translational one.
        dynamic: Also draw the acceleration ellipsoid J H^-1 (needs physical inertia).
        animate: Compute and add the self-motion / free-swinging animation.
        worst: Record the worst f-joint failure ``(f, joints, value, bound)`` in the panel
            (set by :meth:`worst_failure`).
        self_motion_length: Joint-space path length of the self-motion each way [rad | m].
        swing_duration: Simulated time of the free-swinging joints [s].
        fps: Animation frame rate [1/s].
        palette: Colours.
        title: Page title; default the scenario's name.
        recolour: Recolour primitive/STL/OBJ link geometry: links moved by a failed joint in
            its failure colour, all others neutral grey (DAE meshes keep their look).
        autoplay: Start the animation when the page opens (else it waits for the
            viewer's Animations controls).
        arm_opacity: Opacity of the recolourable link geometry, (0, 1]; below 1 the
            ellipsoids and markers inside the links show through.
        marker_scale: Size of the joint rings relative to the default (7 % of the arm size).
        camera_direction: World direction from the arm towards the camera; default a side
            view normal to the plane the joints lie in (front-right, above otherwise).

    Raises:
        UnknownJointError: A joint that is not an arm joint (lists the arm's joints).
        FailureSetError: A joint both locked and free, or named twice.
        ConfigurationError: A bad configuration.
        DynamicsUnavailableError: ``dynamic=True`` for an arm without physical inertia.
    """

    def __init__(
        self,
        arm: Arm,
        q: ArrayLike | None = None,
        *,
        locked: Iterable[str | int] = (),
        free: Iterable[str | int] = (),
        task: str | Sequence[str] | Task | None = None,
        rotational: bool = False,
        dynamic: bool = False,
        animate: bool = True,
        worst: tuple[int, tuple[str, ...], float, float] | None = None,
        self_motion_length: float = 0.8,
        swing_duration: float = 2.0,
        fps: float = 30.0,
        palette: geo.Palette | None = None,
        title: str | None = None,
        recolour: bool = True,
        autoplay: bool = True,
        arm_opacity: float = 1.0,
        marker_scale: float = 1.0,
        camera_direction: ArrayLike | None = None,
    ) -> None:
        self.arm = arm
        self.recolour = bool(recolour)
        self.autoplay = bool(autoplay)
        if not (0.0 < float(arm_opacity) <= 1.0):
            raise FtpinError(f"arm_opacity must be in (0, 1]; got {arm_opacity!r}")
        if not (np.isfinite(marker_scale) and marker_scale > 0):
            raise FtpinError(f"marker_scale must be positive; got {marker_scale!r}")
        self.arm_opacity = float(arm_opacity)
        self._marker_scale = float(marker_scale)
        self._camera_direction: FloatArray | None = None
        if camera_direction is not None:
            cd = np.asarray(camera_direction, dtype=float)
            if cd.shape != (3,) or not np.all(np.isfinite(cd)) or np.linalg.norm(cd) < 1e-9:
                raise FtpinError(f"camera_direction must be a non-zero 3-vector; got {cd}")
            self._camera_direction = cd / np.linalg.norm(cd)
        self.palette = palette or geo.Palette()
        qq = arm.q_ref if q is None else q
        self.q: FloatArray = np.array(arm.check_configuration(qq), dtype=float)
        if self.q.ndim != 1:
            from ftpin.errors import ConfigurationError

            raise ConfigurationError("FailureScene takes one configuration of shape (n,)")
        self.locked_idx = joint_set(arm, locked)
        self.free_idx = joint_set(arm, free)
        both = set(self.locked_idx) & set(self.free_idx)
        if both:
            raise FailureSetError(
                f"joints {', '.join(arm.joint_names[i] for i in sorted(both))} are both "
                f"locked and free-swinging; a failed joint is one or the other"
            )
        self.task = Task.parse(arm.default_task if task is None else task)
        self.rotational = bool(rotational)
        self.dynamic = bool(dynamic)
        if self.dynamic:
            arm.require_dynamics()
        self.fps = float(fps)
        self.window = RecordingWindow()
        self.visualizer = meshcat.Visualizer(window=self.window)
        self.problems: list[str] = []
        self.self_motion: SelfMotion | None = None
        self.free_swing: FreeSwing | None = None
        self.swing_start: float = 0.0
        self._data = arm.model.createData()
        self.visuals, problems = load_visuals(arm)
        self.problems.extend(problems)
        self._reach = self._characteristic_length()
        self._joint_nodes: dict[int, str] = {}
        self._draw_arm()
        self._draw_markers()
        scales = self._draw_ellipsoids()
        sm_text, swing_text = "", ""
        if animate:
            sm_text, swing_text = self._animate(self_motion_length, swing_duration)
        else:
            sm_text = "none (animate=False)"
        self.summary = self._summarise(worst, scales, sm_text, swing_text)
        self.title = title or self.summary.title
        for msg in self.problems:
            warnings.warn(msg, VizWarning, stacklevel=2)

    # ------------------------------------------------------------------ construction
    @classmethod
    def worst_failure(
        cls,
        arm: Arm,
        q: ArrayLike | None = None,
        f: int = 1,
        *,
        task: str | Sequence[str] | Task | None = None,
        **kwargs: Any,
    ) -> FailureScene:
        """The scene of the worst f-joint locked failure at q (minimum rho_S, SPEC §2) for the
        task (default ``arm.default_task``).

        Raises:
            FailureSetError: f not in 1..n.
        """
        if isinstance(f, bool) or not isinstance(f, (int, np.integer)) or not 1 <= f <= arm.n:
            raise FailureSetError(f"number of failed joints must be 1..{arm.n}; got {f!r}")
        qq = np.array(arm.check_configuration(arm.q_ref if q is None else q), dtype=float)
        J = arm.jacobian(qq, arm.default_task if task is None else task)
        wc = indices.worst_case(J, int(f))
        if np.isnan(wc.value):
            raise FtpinError(
                "the Jacobian is singular at this configuration: no failure "
                "ranking (relative manipulability undefined, SPEC §2)"
            )
        names = tuple(arm.joint_names[int(j)] for j in np.atleast_1d(wc.joints))
        return cls(
            arm,
            qq,
            locked=names,
            task=task,
            worst=(int(f), names, float(wc.value), float(wc.bound)),
            **kwargs,
        )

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

    def _joint_placements(self, q: FloatArray) -> list[FloatArray]:
        pin.forwardKinematics(self.arm.model, self._data, self.arm.to_pinocchio(q))
        return [self._data.oMi[j].homogeneous.copy() for j in range(self.arm.model.njoints)]

    def _tool(self, q: FloatArray) -> FloatArray:
        return _matrix(self.arm.tip_placement(q).homogeneous)

    def _characteristic_length(self) -> float:
        """Size of the arm [m]: its joint-to-tool path length or its visual extent."""
        oMi = self._joint_placements(self.q)
        pts = [T[:3, 3] for T in oMi[1:]] + [self._tool(self.q)[:3, 3]]
        length = float(sum(np.linalg.norm(pts[k + 1] - pts[k]) for k in range(len(pts) - 1)))
        extent = [oMi[0][:3, 3]]
        for vis in self.visuals:
            T = oMi[vis.joint] @ vis.placement
            half = 0.5 * max(vis.params) if vis.params else 0.0
            extent += [T[:3, 3] - half, T[:3, 3] + half]
        span = float(np.max(np.ptp(np.array(extent + pts), axis=0)))
        self._span = float(np.clip(span, 0.15, 20.0))
        # a folded arm's path length overstates its size: cap it by the visible extent
        return float(np.clip(max(min(length, 1.5 * span), span), 0.2, 20.0))

    @property
    def marker_radius(self) -> float:
        """Radius of the joint rings [m]."""
        return 0.07 * self._reach * self._marker_scale

    def camera_direction(self) -> FloatArray:
        """Unit vector from the camera target towards the camera (world axes)."""
        if self._camera_direction is not None:
            return self._camera_direction
        default = np.array([1.0, 0.75, 0.55]) / np.linalg.norm([1.0, 0.75, 0.55])
        pts = np.array(
            [T[:3, 3] for T in self._joint_placements(self.q)[1:]] + [self._tool(self.q)[:3, 3]]
        )
        centred = pts - pts.mean(axis=0)
        _, sv, Vt = np.linalg.svd(centred)
        if len(sv) < 2 or sv[0] < 1e-6 or sv[1] < 0.05 * sv[0]:
            return default  # joints (nearly) on a line or a point: no plane to face
        normal = Vt[-1]
        horizontal = normal - normal[2] * np.array([0.0, 0.0, 1.0])
        if np.linalg.norm(horizontal) < 0.3:
            return default  # the arm lies flat: look from the front-right, above
        horizontal /= np.linalg.norm(horizontal)
        if horizontal @ np.array([1.0, -0.5, 0.0]) < 0:
            horizontal = -horizontal
        # turn 30 deg about z for some depth, and look down 25 deg
        c, s_ = np.cos(np.radians(30)), np.sin(np.radians(30))
        h = np.array(
            [c * horizontal[0] - s_ * horizontal[1], s_ * horizontal[0] + c * horizontal[1], 0.0]
        )
        d = np.cos(np.radians(25)) * h + np.array([0.0, 0.0, np.sin(np.radians(25))])
        return np.asarray(d / np.linalg.norm(d), dtype=float)

    def _joint_node(self, jid: int) -> str:
        if jid not in self._joint_nodes:
            name = "base" if jid == 0 else f"j{jid:02d}_{_node(self.arm.model.names[jid])}"
            self._joint_nodes[jid] = name
        return self._joint_nodes[jid]

    def _set_mesh(
        self,
        path: tuple[str, ...],
        mesh: geo.TriMesh,
        colour: int,
        opacity: float = 1.0,
        T: ArrayLike | None = None,
    ) -> None:
        mat = mg.MeshPhongMaterial(color=colour, transparent=opacity < 1.0, opacity=opacity)
        node = self._v(*path)
        node.set_object(mg.TriangularMeshGeometry(mesh.vertices, mesh.faces), mat)
        if T is not None:
            node.set_transform(_matrix(T))

    # ------------------------------------------------------------------ 1. the arm
    def _draw_arm(self) -> None:
        visuals = self.visuals
        failed_joint = {
            self.arm.model.getJointId(self.arm.joint_names[i]): i for i in self.failed_idx
        }
        urdf_dir = Path(self.arm.urdf_path).parent if self.arm.urdf_path is not None else None
        roots = allowed_roots(urdf_dir, self.arm.package_dirs)
        oMi = self._joint_placements(self.q)
        for jid in range(self.arm.model.njoints):
            self._v("arm", self._joint_node(jid)).set_transform(oMi[jid])
        for k, vis in enumerate(visuals):
            node_path = ("arm", self._joint_node(vis.joint), f"visual{k:02d}_{_node(vis.name)}")
            colour = _rgb_int(vis.rgba)
            if vis.recolourable and self.recolour:
                # failure colours must mean failure only: every other link goes neutral
                colour = self.palette.working
                if vis.joint in failed_joint:
                    i = failed_joint[vis.joint]
                    colour = self.palette.locked if i in self.locked_idx else self.palette.free
            opacity = vis.rgba[3] * self.arm_opacity
            material = mg.MeshPhongMaterial(
                color=colour, transparent=opacity < 1.0, opacity=opacity
            )
            node = self._v(*node_path)
            T = vis.placement
            if vis.kind == "dae":
                assert vis.path is not None
                text = vis.path.read_text(encoding="utf-8", errors="replace")
                obj = {
                    "metadata": {"version": 4.5, "type": "Object"},
                    "geometries": [],
                    "materials": [],
                    "object": {
                        "uuid": str(uuid.uuid1()),
                        "type": "_meshfile_object",
                        "format": "dae",
                        "data": text,
                        "resources": _dae_resources(vis.path, text, roots),
                        "matrix": _floats(np.diag([*vis.scale, 1.0]).flatten()),
                    },
                }
                self.window.send_lowered(
                    {"type": "set_object", "path": node.path.lower(), "object": obj}
                )
                node.set_transform(_matrix(T))
                continue
            geom: Any
            if vis.kind == "box":
                geom = mg.Box(list(vis.params))
            elif vis.kind == "sphere":
                geom = mg.Sphere(vis.params[0])
            elif vis.kind in ("cylinder", "capsule", "cone"):
                r, length = vis.params
                if vis.kind == "cylinder":
                    mesh = geo.cylinder(r, length)
                elif vis.kind == "capsule":
                    mesh = geo.capsule(r, length)
                else:
                    mesh = geo.transform(geo.cone(r, length), _tz(-length / 2))
                geom = mg.TriangularMeshGeometry(mesh.vertices, mesh.faces)
            elif vis.kind == "stl":
                assert vis.path is not None
                geom = _Scaled(mg.StlMeshGeometry.from_file(str(vis.path)), vis.scale)
            else:
                assert vis.path is not None
                geom = _Scaled(mg.ObjMeshGeometry.from_file(str(vis.path)), vis.scale)
            node.set_object(geom, material)
            node.set_transform(_matrix(T))

    # ------------------------------------------------------------------ 2. markers
    def _joint_axis_local(self, jid: int) -> FloatArray:
        pin.forwardKinematics(self.arm.model, self._data, self.arm.to_pinocchio(self.q))
        S = np.asarray(self._data.joints[jid].S).reshape(6, -1)[:, 0]
        ang, lin = S[3:], S[:3]
        return ang if np.linalg.norm(ang) > 1e-9 else lin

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
            R = max(self.marker_radius, 1.5 * link_r * self._marker_scale)
            tube = 0.12 * R
            frame = geo.frame_from_z(self._joint_axis_local(jid))
            base = ("arm", self._joint_node(jid), "marker")
            if i in self.locked_idx:
                self._set_mesh((*base, "locked_ring"), geo.torus(R, tube), p.locked, T=frame)
                lock = geo.padlock(0.9 * R)
                T = frame @ _tx(1.9 * R)
                self._set_mesh((*base, "locked_padlock"), lock, p.locked, T=T)
            elif i in self.free_idx:
                self._set_mesh((*base, "free_ring"), geo.torus(R, 0.5 * tube), p.free, T=frame)
                self._set_mesh(
                    (*base, "free_arrow"), geo.swing_arrow(1.35 * R, tube), p.free, T=frame
                )
            else:
                self._set_mesh(
                    (*base, "working_ring"), geo.torus(0.9 * R, 0.35 * tube), p.working, T=frame
                )
        tool = self._tool(self.q)
        self._v("tool").set_object(
            mg.Sphere(0.012 * self._reach), mg.MeshPhongMaterial(color=p.tool)
        )
        self._v("tool").set_transform(tool)

    # ------------------------------------------------------------------ 3. ellipsoids
    def _draw_ellipsoids(self) -> tuple[float, float | None]:
        rows = slice(3, 6) if self.rotational else slice(0, 3)
        J = self.arm.jacobian(self.q, "spatial")
        active = [i for i in range(self.arm.n) if i not in self.failed_idx]
        tool = self._tool(self.q)[:3, 3]
        size = 0.25 * self._reach
        floor = 0.004 * self._reach
        p = self.palette

        def draw(name: str, M: FloatArray, colour: int, opacity: float, scale: float) -> None:
            radii, U = geo.ellipsoid_axes(M)
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = U, tool
            mat = mg.MeshPhongMaterial(color=colour, transparent=True, opacity=opacity)
            node = self._v("ellipsoids", name)
            node.set_object(mg.Ellipsoid(_floats(np.maximum(radii * scale, floor))), mat)
            node.set_transform(T)

        before = J[rows]
        smax = float(np.linalg.svd(before, compute_uv=False)[0])
        vscale = size / smax if smax > 0 else 1.0
        draw("velocity_before", before, p.velocity_before, 0.25, vscale)
        draw("velocity_after", before[:, active], p.velocity_after, 0.6, vscale)
        ascale: float | None = None
        if self.dynamic:
            H = self.arm.inertia(self.q)
            Ab = np.linalg.solve(H, J.T).T[rows]  # J H^-1
            R = [i for i in range(self.arm.n) if i not in self.locked_idx]
            act = [R.index(i) for i in active]
            HRR = H[np.ix_(R, R)]
            Aa = np.linalg.solve(HRR, J[:, R].T).T[rows][:, act]  # J_R (H_RR)^-1 [:, A]
            amax = float(np.linalg.svd(Ab, compute_uv=False)[0])
            ascale = 0.8 * size / amax if amax > 0 else 1.0
            draw("acceleration_before", Ab, p.acceleration_before, 0.2, ascale)
            draw("acceleration_after", Aa, p.acceleration_after, 0.55, ascale)
        return vscale, ascale

    # ------------------------------------------------------------------ 4. animation
    def _animate(self, length: float, duration: float) -> tuple[str, str]:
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
            anim = Animation(default_framerate=self.fps)
            for k, qk in enumerate(frames):
                oMi = self._joint_placements(qk)
                with anim.at_frame(self.visualizer, k) as frame:
                    for jid in range(1, self.arm.model.njoints):
                        frame[ROOT]["arm"][self._joint_node(jid)].set_transform(oMi[jid])
                    frame[ROOT]["tool"].set_transform(self._tool(qk))
            self.visualizer.set_animation(anim, play=self.autoplay, repetitions=10000)
            self.animation_q: FloatArray = np.array(frames)
        else:
            self.animation_q = np.array([self.q])
        return sm_text, swing_text

    # ------------------------------------------------------------------ 5. summary
    def _summarise(
        self,
        worst: tuple[int, tuple[str, ...], float, float] | None,
        scales: tuple[float, float | None],
        sm_text: str,
        swing_text: str,
    ) -> SceneSummary:
        J = self.arm.jacobian(self.q, self.task)
        S = list(self.failed_idx)
        w = float(indices.manipulability(J))
        w_after = float(indices.reduced_manipulability(J, S)) if S else w
        rho = float(indices.relative_manipulability(J, S))
        d = d_after = d_rel = None
        notes = list(self.problems)
        if self.arm.has_dynamics:
            H = self.arm.inertia(self.q)
            d = float(indices.dynamic_manipulability(J, H))
            d_after = float(indices.dynamic_mixed(J, H, list(self.locked_idx), list(self.free_idx)))
            d_rel = float(
                indices.relative_dynamic_index(J, H, list(self.locked_idx), list(self.free_idx))
            )
        else:
            notes.append(f"dynamic indices unavailable: {self.arm.dynamics_problem}")
        return SceneSummary(
            robot=str(getattr(self.arm, "name", "robot")),
            tip=self.arm.tip,
            task=self.task.name,
            m=self.task.m,
            n=self.arm.n,
            joint_names=tuple(self.arm.joint_names),
            q=tuple(_floats(self.q)),
            locked=self.locked,
            free=self.free,
            manipulability=w,
            manipulability_after=w_after,
            relative_manipulability=rho,
            worst=worst,
            dynamic=d,
            dynamic_after=d_after,
            relative_dynamic=d_rel,
            velocity_scale=scales[0],
            acceleration_scale=scales[1],
            ellipsoid="rotational" if self.rotational else "translational",
            self_motion=sm_text,
            swing=swing_text,
            notes=tuple(notes),
        )

    # ------------------------------------------------------------------ output
    def camera_target(self) -> FloatArray:
        """World point the camera looks at: the middle of the arm's joints and tool [m]."""
        pts = [T[:3, 3] for T in self._joint_placements(self.q)] + [self._tool(self.q)[:3, 3]]
        return np.asarray(0.5 * (np.min(pts, axis=0) + np.max(pts, axis=0)), dtype=float)

    def _camera_commands(self) -> list[dict[str, Any]]:
        """Camera from the front-right, above (MeshCat's camera node is Y-up inside)."""
        target = self.camera_target()
        eye = target + self.camera_direction() * (1.5 * self._span + 0.1)
        return [
            {
                "type": "set_property",
                "path": "/Cameras/default/rotated/<object>",
                "property": "position",
                "value": [float(eye[0]), float(eye[2]), float(-eye[1])],
            },
            {"type": "set_property", "path": "/Axes", "property": "visible", "value": False},
        ]

    def all_commands(self) -> list[dict[str, Any]]:
        """The scene's commands plus the camera placement."""
        return [*self.commands, *self._camera_commands()]

    def to_html(self, *, panel: str = "open") -> str:
        """The scene as one self-contained HTML page (no server, no network requests).

        Args:
            panel: ``"open"``, ``"collapsed"`` (title only, click to expand) or ``"none"``.
        """
        if panel not in ("open", "collapsed", "none"):
            raise FtpinError(f"panel must be 'open', 'collapsed' or 'none'; got {panel!r}")
        html = (
            ""
            if panel == "none"
            else self.summary.to_html(self.palette, collapsed=panel == "collapsed")
        )
        return static_html(
            self.all_commands(),
            title=self.title,
            panel_html=html,
            camera_target=_floats(self.camera_target()),
        )

    def save_html(
        self, path: str | os.PathLike[str], *, force: bool = False, panel: str = "open"
    ) -> Path:
        """Write :meth:`to_html` to ``path`` atomically.

        Raises:
            OutputExistsError: ``path`` exists and ``force`` is false.
            FtpinError: The folder is missing or not writable, or ``path`` is a folder.
        """
        check_writable(path, force=force)
        return write_text_atomic(path, self.to_html(panel=panel), force=force)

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
        if mode == "inline" or (mode == "auto" and _in_jupyter()):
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
        print(f"ftpin: live view of {self.title} at {server.web_url} (listening on 127.0.0.1 only)")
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


class _Scaled(mg.Geometry):  # type: ignore[misc]
    """A mesh-file geometry with a (symmetric, diagonal) scale as intrinsic transform."""

    def __init__(self, inner: Any, scale: Sequence[float]) -> None:
        super().__init__()
        self.inner = inner
        self.uuid = inner.uuid
        self.scale = _floats(scale)

    def intrinsic_transform(self) -> FloatArray:
        return np.diag([*self.scale, 1.0])

    def lower(self, object_data: Any) -> Any:
        return self.inner.lower(object_data)


def _rgb_int(rgba: Sequence[float]) -> int:
    r, g, b = (int(np.clip(round(c * 255), 0, 255)) for c in rgba[:3])
    return r << 16 | g << 8 | b


def _tx(x: float) -> FloatArray:
    T = np.eye(4)
    T[0, 3] = x
    return T


def _tz(z: float) -> FloatArray:
    T = np.eye(4)
    T[2, 3] = z
    return T


def _in_jupyter() -> bool:
    ip = sys.modules.get("IPython")
    if ip is None:
        return False
    try:
        shell = ip.get_ipython()  # type: ignore[attr-defined]
    except Exception:
        return False
    return shell is not None and "IPKernelApp" in getattr(shell, "config", {})


def has_display() -> bool:
    """Whether a graphical browser can plausibly be opened (macOS/Windows or X/Wayland)."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def open_url(url: str) -> bool:
    """Try to open ``url`` in a browser; False (and a hint on stderr) when there is none."""
    import webbrowser

    if has_display():
        try:
            if webbrowser.open(url, new=2):
                return True
        except webbrowser.Error:
            pass
    print(
        f"ftpin: no display or browser found; open {url} in a browser on this machine",
        file=sys.stderr,
    )
    return False
