"""Reading and writing files: URDF/SRDF intake and emission, DH tables, Jacobians,
configurations, bounded input and safe output."""

from ftpin.io.configurations import configuration_from_degrees, read_configurations
from ftpin.io.files import check_writable, write_bytes_atomic, write_text_atomic
from ftpin.io.tables import TABLE_SUFFIXES, read_jacobian, read_table, write_table

__all__ = [
    "TABLE_SUFFIXES",
    "check_writable",
    "configuration_from_degrees",
    "read_configurations",
    "read_jacobian",
    "read_table",
    "write_bytes_atomic",
    "write_table",
    "write_text_atomic",
]
