"""URDF intake (strict checks) and emission (DH tables to URDF)."""

from ftpin.io.urdf.check import UrdfInfo, UrdfJoint, UrdfLink, check_urdf, read_urdf

__all__ = ["UrdfInfo", "UrdfJoint", "UrdfLink", "check_urdf", "read_urdf"]
