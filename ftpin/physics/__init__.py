"""The physics of a failure under gravity (docs/theory.md §9): the torques that hold the arm
(:func:`holding_torques`) and where in the post-failure workspace it can be held
(:func:`holding_workspace`), its free fall when joints swing freely (:func:`free_fall`),
whether the healthy joints can arrest a free joint (:func:`arrest`), and the tool velocity
jump when brakes stop moving joints (:func:`velocity_jump`)."""

from ftpin.physics.actuators import LIMIT_KINDS, actuator_limits
from ftpin.physics.arrest import ARREST_RTOL, Arrest, arrest
from ftpin.physics.errors import ActuatorLimitError, PhysicsError
from ftpin.physics.free_fall import FreeFall, free_fall
from ftpin.physics.gravity import STANDARD_GRAVITY, GravityModel, check_gravity
from ftpin.physics.holding import Holding, holding_torques
from ftpin.physics.holding_workspace import HoldingWorkspace, holding_workspace
from ftpin.physics.velocity_jump import JUMP_PARTS, VelocityJump, locked_sets, velocity_jump

__all__ = [
    "ARREST_RTOL",
    "JUMP_PARTS",
    "LIMIT_KINDS",
    "STANDARD_GRAVITY",
    "ActuatorLimitError",
    "Arrest",
    "FreeFall",
    "GravityModel",
    "Holding",
    "HoldingWorkspace",
    "PhysicsError",
    "VelocityJump",
    "actuator_limits",
    "arrest",
    "check_gravity",
    "free_fall",
    "holding_torques",
    "holding_workspace",
    "locked_sets",
    "velocity_jump",
]
