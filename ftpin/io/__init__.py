"""Reading and writing files: URDF/SRDF intake, DH tables, safe output."""

__all__: list[str] = []
