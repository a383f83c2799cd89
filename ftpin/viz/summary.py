"""What a failure view shows, in numbers and words: :class:`SceneSummary` and its panel.

The panel names the scenario, lists the configuration (degrees for revolute joints, metres
for prismatic ones), the kinematic indices (docs/theory.md §2: w (4.1), w_S (4.3),
rho_S (4.4), the worst-case bound (4.37)), the dynamic ones (docs/theory.md §3), the scales
the ellipsoids are drawn at, the animation's parts and any notes.
"""

from __future__ import annotations

import html as _html
from dataclasses import dataclass, field

import numpy as np

from ftpin.viz import geometry as geo

__all__ = ["SceneSummary"]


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
        manipulability: w(J) of the intact arm (docs/theory.md §2, 4.1) in task units.
        manipulability_after: w of the working columns (4.3), 0 when fewer than m remain.
        relative_manipulability: rho_S over the failed set S = L u F (4.4); 1 without failures;
            ``nan`` when J is singular.
        worst: ``(f, joint names, value, bound)`` of the worst f-joint failure if asked.
        dynamic: d = w(J H^-1) (4.8), or ``None`` without dynamics.
        dynamic_after: Physical failed-joint dynamic index (docs/theory.md §3 and §8), or
            ``None``.
        relative_dynamic: dynamic_after / dynamic, or ``None``.
        velocity_scale: Display length per unit of the velocity ellipsoid [m per m/s or
            m per rad/s].
        acceleration_scale: Display length per unit of the acceleration ellipsoid, or ``None``.
        ellipsoid: ``"translational"`` or ``"rotational"``.
        self_motion: Description of the self-motion animation.
        swing: Description of the free-swinging animation.
        notes: Other remarks (meshes left out, dynamics unavailable, ...).
        prismatic: Per joint, whether it is prismatic (its q is shown in m, not deg).
        floor: Height of the floor grid [m] (world z), e.g. a designed arm's lowest point.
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
    prismatic: tuple[bool, ...] = ()
    floor: float = 0.0

    @property
    def title(self) -> str:
        """One line naming the scenario."""
        parts = []
        if self.locked:
            parts.append("locked " + ", ".join(self.locked))
        if self.free:
            parts.append("free-swinging " + ", ".join(self.free))
        return f"{self.robot}: " + ("; ".join(parts) if parts else "no failure")

    def configuration_line(self) -> str:
        """``q [deg] = ...``; prismatic joints in metres, marked ``m``."""
        kinds = self.prismatic or (False,) * len(self.q)
        if not any(kinds):
            return "q [deg] = " + ", ".join(f"{np.degrees(v):.1f}" for v in self.q)
        values = (
            f"{v:.3f} m" if p else f"{np.degrees(v):.1f}"
            for v, p in zip(self.q, kinds, strict=True)
        )
        return "q [deg; prismatic joints in m] = " + ", ".join(values)

    def lines(self) -> list[str]:
        """The panel as plain text lines."""

        def num(x: float | None) -> str:
            if x is None:
                return "n/a"
            return "singular" if np.isnan(x) else f"{x:.6g}"

        out = [
            self.title,
            f"tool {self.tip}, task {self.task} (m={self.m}, n={self.n})",
            self.configuration_line(),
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
        if self.floor != 0.0:
            out.append(
                f"floor drawn at the arm's lowest point, z = {self.floor:.3g} m (the design "
                "itself is not moved)"
            )
        out.extend(self.notes)
        return out

    def __str__(self) -> str:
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
