"""URDF intake (strict checks) and emission (DH tables to URDF)."""
