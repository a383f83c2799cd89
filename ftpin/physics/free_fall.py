"""Free fall: the motion after joints start to swing freely under gravity while the healthy
joints keep their pre-failure (holding) torques (docs/theory.md §9.2).

Pinocchio's forward dynamics (``aba``) on the arm -- on its reduced model when joints are
locked -- gives the accelerations; the motion is integrated with classical RK4 at a fixed
step h, and again at h/2 for the error of the fall time (Richardson: the error of an RK4 time
is about 16/15 of the difference of the two).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.arm import Arm
from ftpin.checks import positive_float
from ftpin.limits import MAX_FALL_STEPS, MAX_FALL_TIME, limit_error
from ftpin.physics.errors import PhysicsError
from ftpin.physics.gravity import GravityModel
from ftpin.physics.scenario import configurations, failure_sets

__all__ = ["FreeFall", "free_fall"]

FloatArray = NDArray[np.float64]
State = tuple[FloatArray, FloatArray]  # (Pinocchio configuration, joint rates)


@dataclass(frozen=True)
class FreeFall:
    """The start of a free fall and its motion.

    Attributes:
        qdd: Initial joint accelerations ``(n,)`` [rad/s² | m/s²]; 0 at locked joints.
        tool_acceleration: Initial classical acceleration of the tool frame ``(6,)``
            [m/s², rad/s²], world-aligned rows ``ax ay az αx αy αz``.
        free: Column indices of the free-swinging joints.
        locked: Column indices of the locked joints.
        distance: The distance [m] the tool point's fall is timed to.
        time: When the tool point is first ``distance`` from its start [s]; ``None`` when
            the fall stopped first (see :attr:`stop`).
        time_error: Estimated error of :attr:`time` [s], ``16/15 |t_h − t_(h/2)|``; ``inf`` when
            the run at h/2 did not reach the distance; ``nan`` without a time.
        stop: Why the integration ended: ``"distance"``, ``"horizon"`` or
            ``"joint limit of <joint>"`` (a joint left its limits: the model stops there).
        times: ``(K,)`` times of the steps [s], from 0.
        q: ``(K, n)`` configurations at those times [rad | m] (run at h).
        v: ``(K, n)`` joint rates at those times [rad/s | m/s]; 0 at locked joints.
        step: The RK4 step h [s].
    """

    qdd: FloatArray
    tool_acceleration: FloatArray
    free: tuple[int, ...]
    locked: tuple[int, ...]
    distance: float
    time: float | None
    time_error: float
    stop: str
    times: FloatArray
    q: FloatArray
    v: FloatArray
    step: float


def free_fall(
    arm: Arm,
    q: ArrayLike,
    free: object,
    gravity: ArrayLike | None = None,
    *,
    locked: object = (),
    distance: float = 0.01,
    horizon: float = 2.0,
    step: float = 1e-3,
) -> FreeFall:
    """The free fall of ``arm`` from rest at ``q`` when ``free`` start to swing (τ_F = 0),
    ``locked`` are held by brakes and the other joints keep the torques g_A(q) that held the
    arm before the failure (docs/theory.md §9.2).

    Args:
        arm: The arm (with physical inertia).
        q: Configuration ``(n,)`` at the failure instant, at rest [rad | m].
        free: The free-swinging joints (names or column indices).
        gravity: Gravity [m/s²] in the URDF world frame; ``None`` is (0, 0, −9.81).
        locked: Locked joints (names or column indices), none of them free.
        distance: Distance of the tool point from its start to time [m], > 0; ``math.inf``
            integrates to the horizon without timing.
        horizon: Longest simulated time [s], at most ``ftpin.limits.MAX_FALL_TIME``.
        step: RK4 step [s], <= ``horizon`` (shortened so that whole steps fill the horizon).

    Raises:
        ConfigurationError: Bad ``q`` (a batch, wrong length, non-finite).
        UnknownJointError, FailureSetError: Bad ``free`` or ``locked``.
        PhysicsError: Bad ``gravity``, ``distance``, ``horizon`` or ``step``.
        LimitError: ``horizon`` or the step count over ``ftpin.limits``.
        DynamicsUnavailableError: The arm has no physical mass and inertia.
    """
    model = GravityModel(arm, gravity)
    F, L = failure_sets(arm, free, locked)
    q0, single = configurations(arm, q)
    if not single:
        raise PhysicsError(f"free_fall takes one configuration of shape ({arm.n},)")
    steps = _step_count(distance, horizon, step)
    sub = arm.locked(L, q0[0]) if L else arm  # its joints are R = the unlocked ones, in order
    fall = GravityModel(sub, model.gravity)
    R = [k for k in range(arm.n) if k not in L]
    x0 = sub.to_pinocchio(q0[0][R])
    tau = fall.gravity_torques(x0[None])[0]
    tau[[R.index(k) for k in F]] = 0.0
    qdd = np.zeros(arm.n)
    qdd[R] = fall.acceleration(x0, np.zeros(len(R)), tau)
    run = _Run(fall, tau, x0, float(distance))
    times, path, rates, t_h, stop = run.integrate(horizon / steps, steps, record=True)
    t_half = run.integrate(horizon / steps / 2, 2 * steps)[3] if t_h is not None else None
    error = math.nan if t_h is None else math.inf if t_half is None else abs(t_h - t_half) * 16 / 15
    Q, V = np.repeat(q0, len(path), axis=0), np.zeros((len(path), arm.n))
    Q[:, R], V[:, R] = path, rates
    return FreeFall(
        qdd=qdd,
        tool_acceleration=fall.tool_acceleration(x0, qdd[R]),
        free=F,
        locked=L,
        distance=float(distance),
        time=t_h,
        time_error=error,
        stop=stop,
        times=times,
        q=Q,
        v=V,
        step=horizon / steps,
    )


def _step_count(distance: float, horizon: float, step: float) -> int:
    """RK4 steps at h of the horizon, checked with the distance before any work."""
    if not (isinstance(distance, (int, float)) and distance == math.inf):
        positive_float(distance, "the fall distance [m]", error=PhysicsError)
    positive_float(horizon, "the fall horizon [s]", error=PhysicsError)
    positive_float(step, "the RK4 step [s]", error=PhysicsError)
    if horizon > MAX_FALL_TIME:
        raise limit_error("the fall horizon", horizon, "MAX_FALL_TIME", unit="s")
    if step > horizon:
        raise PhysicsError(f"the RK4 step {step:g} s is longer than the horizon {horizon:g} s")
    steps = math.ceil(horizon / step - 1e-9)
    if 3 * steps > MAX_FALL_STEPS:
        raise limit_error(
            "the fall's RK4 steps (3 horizon / step: at h and at h/2)",
            f"{3 * steps:,}",
            "MAX_FALL_STEPS",
            hint="give a longer step or a shorter horizon",
        )
    return steps


class _Run:
    """RK4 runs of one fall: constant torques ``tau`` from rest at ``x0``."""

    def __init__(self, fall: GravityModel, tau: FloatArray, x0: FloatArray, distance: float):
        self.fall, self.tau, self.x0, self.distance = fall, tau, x0, distance
        self.p0 = fall.tool_position(x0)
        self.arm = fall.arm

    def rk4(self, state: State, h: float) -> State:
        """One classical RK4 step of length ``h`` (stages moved on the configuration space by
        ``pin.integrate``, exact for revolute, continuous and prismatic joints)."""
        x, v = state
        acc = self.acceleration
        a1 = acc(x, v)
        v2 = v + 0.5 * h * a1
        a2 = acc(self.fall.integrate(x, 0.5 * h * v), v2)
        v3 = v + 0.5 * h * a2
        a3 = acc(self.fall.integrate(x, 0.5 * h * v2), v3)
        v4 = v + h * a3
        a4 = acc(self.fall.integrate(x, h * v3), v4)
        x_next = self.fall.integrate(x, h / 6 * (v + 2 * v2 + 2 * v3 + v4))
        return x_next, v + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)

    def acceleration(self, x: FloatArray, v: FloatArray) -> FloatArray:
        """q̈ from ABA under the fall's constant torques."""
        return self.fall.acceleration(x, v, self.tau)

    def moved(self, x: FloatArray) -> float:
        """How far the tool point is from its start [m], minus the distance."""
        return float(np.linalg.norm(self.fall.tool_position(x) - self.p0)) - self.distance

    def crossing(self, state: State, h: float) -> float:
        """The part s of a step of ``h`` from ``state`` at which the tool point reaches the
        distance: bisection on an RK4 step of length s, to 1e-15 h."""
        lo, hi = 0.0, h
        while hi - lo > 1e-15 * h:
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if self.moved(self.rk4(state, mid)[0]) >= 0 else (mid, hi)
        return hi

    def integrate(
        self, h: float, steps: int, *, record: bool = False
    ) -> tuple[FloatArray, FloatArray, FloatArray, float | None, str]:
        """``steps`` RK4 steps of ``h``: (times, configurations and rates if ``record``, the
        time the tool point reaches the distance or None, why it stopped)."""
        state: State = (self.x0, np.zeros(self.arm.n))
        path, rates = [self.arm.from_pinocchio(self.x0)], [state[1]]
        time, stop = None, "horizon"
        for k in range(steps):
            nxt = self.rk4(state, h)
            theta = self.arm.from_pinocchio(nxt[0])
            if record:
                path.append(theta)
                rates.append(nxt[1])
            if self.distance < math.inf and self.moved(nxt[0]) >= 0:
                time, stop = k * h + self.crossing(state, h), "distance"
                break
            out = (theta < self.arm.lower - 1e-12) | (theta > self.arm.upper + 1e-12)
            if np.any(out):
                stop = f"joint limit of {self.arm.joint_names[int(np.argmax(out))]}"
                break
            state = nxt
        return np.arange(len(path), dtype=float) * h, np.array(path), np.array(rates), time, stop
