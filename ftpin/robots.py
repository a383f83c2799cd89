"""The example-robot-data arms ftpin can analyse by name.

example-robot-data 6 ships its robot files (URDF, SRDF, meshes) but no importable Python
module, and its separate loader package pins another data version. ftpin therefore locates
the installed data folder itself (``.../share/example-robot-data/robots``) and keeps a small
curated table of the fixed-base arms in it, each with its tool frame and reference posture.
"""

from __future__ import annotations

import importlib.metadata
import os
import site
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from ftpin.errors import FtpinError, UnknownRobotError

__all__ = [
    "BUILTIN_ROBOTS",
    "EXAMPLE_ROBOTS",
    "BuiltinRobot",
    "ExampleRobot",
    "example_robot",
    "example_robots_dir",
    "known_robots",
    "planar_3r_urdf",
]


@dataclass(frozen=True)
class ExampleRobot:
    """An arm shipped by example-robot-data.

    Attributes:
        name: The name ftpin knows it by, e.g. ``"panda"``.
        urdf: URDF path relative to the ``robots`` folder.
        srdf: SRDF path relative to the ``robots`` folder, or ``None``.
        tip: Tool frame analysed by default.
        reference: SRDF ``group_state`` used as reference configuration, or ``None``.
        description: One line for ``ftpin robots``.
        q_ref_deg: Reference configuration [deg] when the robot has no usable SRDF posture
            (its own is singular or outside its limits); ``None`` to use :attr:`reference`
            or the middle of the joint limits.
        task: The task analysed by default (arms with fewer than 6 joints get a smaller one).
    """

    name: str
    urdf: str
    srdf: str | None
    tip: str
    reference: str | None
    description: str
    q_ref_deg: tuple[float, ...] | None = None
    task: str = "spatial"

    @property
    def urdf_path(self) -> Path:
        """Absolute path of the installed URDF."""
        return example_robots_dir() / self.urdf

    @property
    def srdf_path(self) -> Path | None:
        """Absolute path of the installed SRDF, if the robot has one."""
        return example_robots_dir() / self.srdf if self.srdf else None

    @property
    def package_dir(self) -> Path:
        """Folder that ``package://example-robot-data/...`` mesh URIs resolve against."""
        return example_robots_dir().parent.parent


EXAMPLE_ROBOTS: dict[str, ExampleRobot] = {
    r.name: r
    for r in (
        ExampleRobot(
            "panda",
            "panda_description/urdf/panda.urdf",
            "panda_description/srdf/panda.srdf",
            "panda_hand_tcp",
            "default",
            "Franka Emika Panda, 7 revolute joints (fingers held)",
        ),
        *(
            ExampleRobot(
                f"ur{size}",
                f"ur_description/urdf/ur{size}_robot.urdf",
                None,
                "tool0",
                None,
                f"Universal Robots UR{size}, 6 revolute joints",
                (0, -60, 90, -120, -90, 0),
            )
            for size in (3, 5, 10)
        ),
        ExampleRobot(
            "xarm7",
            "xarm_description/urdf/xarm7.urdf",
            "xarm_description/srdf/xarm7.srdf",
            "link_eef",
            None,
            "UFactory xArm7, 7 revolute joints",
            (0, -30, 0, 60, 0, 90, 0),
        ),
        ExampleRobot(
            "z1",
            "z1_description/urdf/z1.urdf",
            "z1_description/srdf/z1.srdf",
            "gripperStator",
            None,
            "Unitree Z1, 6 revolute joints (gripper held)",
        ),
        ExampleRobot(
            "kinova",
            "kinova_description/robots/kinova.urdf",
            "kinova_description/srdf/kinova.srdf",
            "j2s6s200_end_effector",
            None,
            "Kinova Jaco j2s6s200, 6 revolute joints (fingers held)",
            (90, 150, 270, 180, 150, 0),
        ),
        ExampleRobot(
            "so101",
            "so_arm_description/urdf/so101.urdf",
            None,
            "gripper_frame_link",
            None,
            "SO-101 arm, 5 revolute joints (jaw held)",
            (0, -30, 60, 30, 0),
            "position",
        ),
        ExampleRobot(
            "baxter_left",
            "baxter_description/urdf/baxter.urdf",
            None,
            "left_hand_link",
            None,
            "Rethink Baxter, left arm, 7 revolute joints (rest held)",
            (0, -30, 0, 60, 0, 30, 0),
        ),
    )
}
"""Arms known by name, in the order ``ftpin robots`` lists them."""


def planar_3r_urdf(
    lengths: tuple[float, float, float] = (1.0, 1.0, 1.0),
    mass: float = 10.0,
    *,
    with_inertia: bool = True,
    limit: float = 3.141592653589793,
) -> str:
    """URDF of the dissertation's chapter-6 planar 3R.

    Links along x of the given lengths [m], joints ``joint1..3`` about z, each link a uniform
    thin rod of ``mass`` [kg] with I = m l^2 / 12 about its centre (a 1e-9 kg m^2 moment
    along the rod keeps the tensor positive definite and changes nothing about z), tool frame
    ``tool`` at the end of link 3. Joint limits [-limit, limit] [rad]. The task is ``vx,vy``.
    """
    parts = ['<?xml version="1.0"?>', '<robot name="planar3r">', '<link name="base_link"/>']
    parent, x = "base_link", 0.0
    for k, length in enumerate(lengths, start=1):
        parts.append(
            f'<joint name="joint{k}" type="revolute"><parent link="{parent}"/>'
            f'<child link="link{k}"/><origin xyz="{x} 0 0"/><axis xyz="0 0 1"/>'
            f'<limit lower="{-limit}" upper="{limit}" effort="100" velocity="2"/></joint>'
        )
        inertial = ""
        if with_inertia:
            i = mass * length**2 / 12.0
            inertial = (
                f'<inertial><origin xyz="{length / 2} 0 0"/><mass value="{mass}"/>'
                f'<inertia ixx="1e-09" iyy="{i}" izz="{i}" ixy="0" ixz="0" iyz="0"/></inertial>'
            )
        parts.append(f'<link name="link{k}">{inertial}</link>')
        parent, x = f"link{k}", length
    parts.append(
        f'<joint name="tool_joint" type="fixed"><parent link="{parent}"/>'
        f'<child link="tool"/><origin xyz="{x} 0 0"/></joint><link name="tool"/>'
    )
    parts.append("</robot>")
    return "\n".join(parts)


@dataclass(frozen=True)
class BuiltinRobot:
    """An arm ftpin builds itself (no files needed), e.g. the dissertation's planar 3R.

    Attributes:
        name: The name ftpin knows it by.
        build: Returns the URDF text.
        tip: Tool frame.
        task: Task analysed by default.
        q_ref_deg: Reference configuration [deg].
        description: One line for ``ftpin robots``.
    """

    name: str
    build: Callable[[], str]
    tip: str
    task: str
    q_ref_deg: tuple[float, ...]
    description: str


BUILTIN_ROBOTS: dict[str, BuiltinRobot] = {
    "planar3r": BuiltinRobot(
        "planar3r",
        planar_3r_urdf,
        "tool",
        "vx,vy",
        (0.0, 30.0, -60.0),
        "the dissertation's chapter-6 planar 3R: unit links, 10 kg thin rods, task vx,vy "
        "(built in)",
    ),
}
"""Arms built by ftpin itself."""


def known_robots() -> list[str]:
    """Every robot name ``Arm.from_example`` and the CLI accept."""
    return [*EXAMPLE_ROBOTS, *BUILTIN_ROBOTS]


def _candidates() -> list[Path]:
    rel = Path("cmeel.prefix") / "share" / "example-robot-data" / "robots"
    out: list[Path] = []
    try:
        dist = importlib.metadata.distribution("example-robot-data")
        out.append(Path(str(dist.locate_file(rel))))
    except importlib.metadata.PackageNotFoundError:
        pass
    # installed locations only: sys.path would include the current folder
    roots = [*site.getsitepackages(), site.getusersitepackages()]
    out += [Path(p) / rel for p in roots if p]
    for var in ("CMAKE_PREFIX_PATH", "AMENT_PREFIX_PATH"):
        for p in os.environ.get(var, "").split(os.pathsep):
            if p:
                out.append(Path(p) / "share" / "example-robot-data" / "robots")
    return out


@lru_cache(maxsize=1)
def example_robots_dir() -> Path:
    """The installed ``share/example-robot-data/robots`` folder.

    Raises:
        FtpinError: example-robot-data is not installed.
    """
    for p in _candidates():
        if (p / "panda_description").is_dir():
            return p.resolve()
    raise FtpinError(
        "example-robot-data is not installed (no share/example-robot-data/robots folder found "
        "in site-packages or CMAKE_PREFIX_PATH); install it with `pip install example-robot-data`"
    )


def example_robot(name: str) -> ExampleRobot | BuiltinRobot:
    """The shipped arm called ``name`` (example-robot-data or built in).

    Raises:
        UnknownRobotError: ``name`` is not a known robot (lists the known ones).
    """
    known: dict[str, ExampleRobot | BuiltinRobot] = {**EXAMPLE_ROBOTS, **BUILTIN_ROBOTS}
    robot = known.get(name.strip().lower()) if isinstance(name, str) else None
    if robot is None:
        raise UnknownRobotError(str(name), known_robots())
    return robot
