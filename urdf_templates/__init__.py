"""URDF/SRDF templates of ftpin's DH emitter (package data, installed as ``ftpin.urdf_templates``).

See README.md in this folder; :mod:`ftpin.io.urdf.emit` fills them. No Python API.
"""

__all__: list[str] = []
