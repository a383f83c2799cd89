"""Reading and writing files: URDF/SRDF intake and emission, DH tables, Jacobians, safe output."""

from ftpin.io.files import write_bytes_atomic, write_text_atomic
from ftpin.io.tables import read_jacobian, read_table, write_table

__all__ = ["read_jacobian", "read_table", "write_bytes_atomic", "write_table", "write_text_atomic"]
