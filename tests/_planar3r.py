"""Test helper: the seed's planar 3R of chapter 6 as a URDF.

Run as a script to write it to a file: ``python3 tests/_planar3r.py r3.urdf``.

Unit links along x, each a uniform thin rod of 10 kg with I = m l^2 / 12 about its centre,
joints ``joint1..joint3`` about z, tool frame ``tool`` at the end of link 3 (task vx,vy).
"""

from __future__ import annotations

__all__ = ["planar3r_urdf"]

_LINK = """  <link name="{name}">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="{m}"/>
      <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/>
    </inertial>
  </link>
"""

_JOINT = """  <joint name="{name}" type="revolute">
    <parent link="{parent}"/>
    <child link="{child}"/>
    <origin xyz="{x} 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="{lo}" upper="{hi}" effort="100" velocity="10"/>
  </joint>
"""


def planar3r_urdf(length: float = 1.0, mass: float = 10.0, limit: float = 3.141592653589793) -> str:
    """URDF text of the planar 3R (seed sec. 6.4), joint limits [-limit, limit] [rad]."""
    i = mass * length**2 / 12.0
    parts = ['<?xml version="1.0"?>\n<robot name="planar3r">\n  <link name="base"/>\n']
    for k in (1, 2, 3):
        parts.append(_LINK.format(name=f"link{k}", m=mass, i=i, ixx=1e-6))
    for k in (1, 2, 3):
        parts.append(
            _JOINT.format(
                name=f"joint{k}",
                parent="base" if k == 1 else f"link{k - 1}",
                child=f"link{k}",
                x=0 if k == 1 else length,
                lo=-limit,
                hi=limit,
            )
        )
    parts.append(
        '  <link name="tool"/>\n  <joint name="tool_joint" type="fixed">\n'
        '    <parent link="link3"/>\n    <child link="tool"/>\n'
        f'    <origin xyz="{length} 0 0"/>\n  </joint>\n</robot>\n'
    )
    return "".join(parts)


if __name__ == "__main__":  # python3 tests/_planar3r.py r3.urdf
    import sys
    from pathlib import Path

    if len(sys.argv) != 2:
        sys.exit("usage: python3 tests/_planar3r.py OUT.urdf")
    out = Path(sys.argv[1])
    if out.exists():
        sys.exit(f"{out} exists; remove it first")
    out.write_text(planar3r_urdf())
    print(f"wrote {out} (planar 3R of the seed's chapter 6; tool frame 'tool')")
