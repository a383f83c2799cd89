"""ftpin: fault tolerance of robot arms to locked and free-swinging joint failures, on Pinocchio."""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["__version__"]
