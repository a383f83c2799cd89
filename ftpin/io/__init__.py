"""Reading and writing files: URDF/SRDF intake and emission, DH tables, Jacobians,
configurations, bounded input and safe output."""

from ftpin.io.configurations import read_configurations
from ftpin.io.files import write_bytes_atomic, write_text_atomic
from ftpin.io.tables import read_jacobian, read_table, write_table

__all__ = [
    "read_configurations",
    "read_jacobian",
    "read_table",
    "write_bytes_atomic",
    "write_table",
    "write_text_atomic",
]
