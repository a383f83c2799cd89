"""ftpin.physics.free_fall (docs/theory.md §9.2): the initial accelerations against the
closed form of a 2R and Pinocchio's ABA called directly, the tool acceleration against finite
differences, the integration against a pendulum's exact fall time and period (elliptic
integrals), an independent integrator (scipy's DOP853 on the 2R's equations written out) and
the energy the constant torques conserve."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from _robots import planar_3r_closed_form, random_mixed_urdf
from scipy.integrate import solve_ivp
from scipy.special import ellipk, ellipkinc

import ftpin
from ftpin import physics
from ftpin.robots import planar_3r_urdf

G = 9.81
IN_PLANE = (0.0, -G, 0.0)
L1, L2, M = 0.7, 0.4, 2.0  # the 2R: rod lengths [m], mass of each rod [kg]


@pytest.fixture(scope="module")
def two() -> ftpin.Arm:
    return ftpin.Arm.from_urdf(planar_3r_urdf((L1, L2), M), tip="tool")


def gravity_2r(q: np.ndarray) -> np.ndarray:
    """g(q) of the 2R under gravity along -y, by hand."""
    c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
    return G * M * np.array([L1 / 2 * c1 + L1 * c1 + L2 / 2 * c12, L2 / 2 * c12])


def pendulum(amplitude: float, angle: float) -> float:
    """Exact time [s] for the 2R's second rod (a physical pendulum, joint 1 locked) released
    at rest at ``amplitude`` from the vertical to reach ``angle``: sqrt(L/g) (K(k) − F(ψ, k)),
    k = sin(amplitude / 2), sin ψ = sin(angle / 2) / k, L = I_pivot / (m l_c)."""
    length = (M * L2**2 / 3) / (M * L2 / 2)
    k = math.sin(amplitude / 2)
    psi = math.asin(math.sin(angle / 2) / k)
    return math.sqrt(length / G) * (ellipk(k * k) - ellipkinc(psi, k * k))


# --------------------------------------------------------------------------- the first instant
@pytest.mark.parametrize("free", [["joint2"], ["joint1"], ["joint1", "joint2"]])
def test_initial_accelerations_of_a_2r_from_its_2x2_equations(two, free) -> None:
    q = np.array([0.4, -1.2])
    _, J, H = planar_3r_closed_form(q, (L1, L2), M)
    g = gravity_2r(q)
    rhs = -g.copy()
    rhs[[k for k in range(2) if f"joint{k + 1}" not in free]] = 0.0  # healthy joints hold g_A
    qdd = np.linalg.solve(H, rhs)
    fall = physics.free_fall(two, q, free, IN_PLANE, distance=math.inf, horizon=0.01)
    np.testing.assert_allclose(fall.qdd, qdd, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(fall.tool_acceleration[:2], J @ qdd, rtol=1e-10, atol=1e-12)
    assert fall.tool_acceleration[5] == pytest.approx(qdd.sum(), rel=1e-10)  # about z
    np.testing.assert_allclose(fall.tool_acceleration[2:5], 0.0, atol=1e-12)


def test_initial_accelerations_are_pinocchio_aba(panda) -> None:
    """The healthy joints keep rnea(q, 0, 0), the free ones get 0 (ABA on the arm model, or on
    Pinocchio's reduced model with the locked joints); the tool acceleration is the second
    derivative of the tool position along q0 + qdd t^2 / 2 (central differences, Richardson
    extrapolated over t and t/2)."""
    q = panda.sample(1, seed=8)[0]
    qp = panda.to_pinocchio(q)
    for free, locked in (([1], []), ([3, 5], [0, 6])):
        keep = [k for k in range(7) if k not in locked]
        model = panda.model
        if locked:
            model = pin.buildReducedModel(panda.model, [k + 1 for k in locked], qp)
        data = model.createData()
        z = np.zeros(len(keep))
        tau = pin.rnea(model, data, qp[keep], z, z).copy()
        tau[[keep.index(f) for f in free]] = 0.0
        expected = np.zeros(7)
        expected[keep] = pin.aba(model, data, qp[keep], z, tau)
        fall = physics.free_fall(panda, q, free, locked=locked, distance=math.inf, horizon=0.01)
        np.testing.assert_allclose(fall.qdd, expected, rtol=1e-10, atol=1e-10)
        assert fall.free == tuple(free) and fall.locked == tuple(locked)
        p0 = panda.tip_placement(q).translation
        p = [panda.tip_placement(q + 0.5 * fall.qdd * t * t).translation for t in (1e-3, 2e-3)]
        second = [2 * (p[0] - p0) / 1e-6, 2 * (p[1] - p0) / 4e-6]  # p(t) = p(-t) on this path
        fd = (4 * second[0] - second[1]) / 3
        np.testing.assert_allclose(fall.tool_acceleration[:3], fd, rtol=1e-6, atol=1e-6)
        alpha = panda.jacobian(q)[3:] @ fall.qdd
        np.testing.assert_allclose(fall.tool_acceleration[3:], alpha, rtol=1e-10, atol=1e-10)


# --------------------------------------------------------------------------- the integration
@pytest.mark.parametrize(("amplitude", "distance"), [(1.0, 0.3), (math.pi / 2, 0.05)])
def test_fall_time_of_a_pendulum_is_exact_and_its_error_estimate_honest(
    two, amplitude, distance
) -> None:
    q = [0.0, -math.pi / 2 + amplitude]  # joint 1 locked at 0: rod 2 hangs from joint 2
    angle = amplitude - 2 * math.asin(distance / (2 * L2))  # the tool is on a circle of r = l2
    exact = pendulum(amplitude, angle)
    fine = physics.free_fall(two, q, ["joint2"], IN_PLANE, locked=["joint1"], distance=distance)
    assert fine.stop == "distance" and fine.time == pytest.approx(exact, abs=1e-10)
    coarse = physics.free_fall(
        two, q, ["joint2"], IN_PLANE, locked=["joint1"], distance=distance, step=0.02
    )
    error = abs(coarse.time - exact)
    assert 1e-9 < error < 1e-5  # RK4 at 20 ms: a real error, not round-off
    assert 0.8 * error < coarse.time_error < 1.25 * error  # Richardson: 16/15 |t_h - t_h/2|


def test_small_swing_period_of_a_pendulum(two) -> None:
    amplitude = 0.02
    q = [0.0, -math.pi / 2 + amplitude]
    swing = physics.free_fall(
        two, q, ["joint2"], IN_PLANE, locked=["joint1"], distance=math.inf, horizon=3.0
    )
    assert swing.stop == "horizon" and swing.time is None and math.isnan(swing.time_error)
    assert swing.times[-1] == pytest.approx(3.0) and swing.q.shape == (3001, 2)
    x = swing.q[:, 1] + math.pi / 2
    i = np.nonzero((x[:-1] > 0) & (x[1:] <= 0))[0]  # downward zero crossings
    crossings = swing.times[i] + swing.step * x[i] / (x[i] - x[i + 1])
    period = np.diff(crossings).mean()
    small = 2 * math.pi * math.sqrt((M * L2**2 / 3) / (M * G * L2 / 2))
    assert period == pytest.approx(small, rel=5e-5)  # small-angle formula: (1 + a^2/16) off
    assert period == pytest.approx(4 * pendulum(amplitude, 1e-300), rel=1e-8)  # exact
    np.testing.assert_array_equal(swing.q[:, 0], 0.0)  # the locked joint stays
    np.testing.assert_array_equal(swing.v[:, 0], 0.0)


def test_2r_fall_against_an_independent_integrator(two) -> None:
    """Joint 2 free, joint 1 keeping g1(q0): DOP853 on H q'' + C q' + g = tau written out."""
    q0 = np.array([0.5, 0.3])
    tau = np.array([gravity_2r(q0)[0], 0.0])
    p0 = planar_3r_closed_form(q0, (L1, L2), M)[0]
    d = 0.1
    h = M * L1 * L2 / 2  # the Coriolis coefficient of a 2R of rods

    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        q, v = y[:2], y[2:]
        H = planar_3r_closed_form(q, (L1, L2), M)[2]
        s = np.sin(q[1])
        b = np.array([-h * s * (2 * v[0] * v[1] + v[1] ** 2), h * s * v[0] ** 2])
        return np.concatenate([v, np.linalg.solve(H, tau - b - gravity_2r(q))])

    def moved(_t: float, y: np.ndarray) -> float:
        return float(np.linalg.norm(planar_3r_closed_form(y[:2], (L1, L2), M)[0] - p0)) - d

    moved.terminal = True  # type: ignore[attr-defined]
    ref = solve_ivp(rhs, (0, 2), np.r_[q0, 0, 0], "DOP853", events=moved, rtol=1e-12, atol=1e-12)
    fall = physics.free_fall(two, q0, ["joint2"], IN_PLANE, distance=d)
    assert fall.time == pytest.approx(ref.t_events[0][0], abs=1e-9)
    np.testing.assert_allclose(fall.q[-1], ref.y_events[0][0][:2], atol=0.02)  # one step on
    assert fall.time_error < 1e-10


def test_constant_torques_conserve_t_plus_v_minus_work(panda) -> None:
    """E = T + V − τ_A·(q_A − q_A(0)) from Pinocchio's energies along the Panda's fall."""
    q0 = panda.q_ref
    fall = physics.free_fall(panda, q0, [2, 4], distance=math.inf, horizon=0.5)
    assert fall.stop == "horizon", fall.stop
    model, data = panda.model, panda.model.createData()
    hold = pin.computeGeneralizedGravity(model, data, panda.to_pinocchio(q0)).copy()
    hold[[2, 4]] = 0.0
    energy = []
    for q, v in zip(fall.q, fall.v, strict=True):
        qp = panda.to_pinocchio(q)
        T = pin.computeKineticEnergy(model, data, qp, v)
        V = pin.computePotentialEnergy(model, data, qp)
        energy.append(T + V - hold @ (q - q0))
    swing = max(fall.v.max(), -fall.v.min())
    assert swing > 1.0  # it falls
    assert np.ptp(energy) < 1e-9


def test_a_joint_limit_stops_the_fall(two) -> None:
    arm = ftpin.Arm.from_urdf(planar_3r_urdf((L1, L2), M, limit=1.0), tip="tool")
    fall = physics.free_fall(
        arm, [0.0, 0.9], ["joint2"], IN_PLANE, locked=["joint1"], distance=1.0, step=1e-3
    )
    assert fall.stop == "joint limit of joint2" and fall.time is None
    assert fall.q[-1, 1] < -1.0 <= fall.q[-2, 1]
    # the rod starts 0.9 + pi/2 from the vertical and reaches -1 rad = pi/2 - 1 from it
    reach = pendulum(0.9 + math.pi / 2, math.pi / 2 - 1.0)
    assert fall.times[-2] <= reach <= fall.times[-1]
    # power loss: every joint free is a valid failure
    loss = physics.free_fall(two, [0.2, 0.1], ["joint1", "joint2"], IN_PLANE, distance=0.01)
    H = planar_3r_closed_form(np.array([0.2, 0.1]), (L1, L2), M)[2]
    np.testing.assert_allclose(loss.qdd, -np.linalg.solve(H, gravity_2r(np.array([0.2, 0.1]))))


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("kwargs", "error", "says"),
    [
        ({"distance": 0.0}, ftpin.PhysicsError, "fall distance"),
        ({"distance": -1.0}, ftpin.PhysicsError, "fall distance"),
        ({"distance": math.nan}, ftpin.PhysicsError, "fall distance"),
        ({"distance": "far"}, ftpin.PhysicsError, "fall distance"),
        ({"horizon": 0.0}, ftpin.PhysicsError, "horizon"),
        ({"horizon": math.inf}, ftpin.PhysicsError, "horizon"),
        ({"horizon": 61.0}, ftpin.limits.LimitError, "MAX_FALL_TIME"),
        ({"step": -1e-3}, ftpin.PhysicsError, "RK4 step"),
        ({"step": 3.0}, ftpin.PhysicsError, "longer than the horizon"),
        ({"horizon": 50.0, "step": 1e-4}, ftpin.limits.LimitError, "MAX_FALL_STEPS"),
    ],
)
def test_bad_fall_settings_are_one_line(two, kwargs, error, says) -> None:
    with pytest.raises(error, match=says) as info:
        physics.free_fall(two, [0.0, 0.0], ["joint2"], IN_PLANE, **kwargs)
    assert "\n" not in str(info.value)


def test_bad_fall_scenarios(two) -> None:
    for call, error in (
        (lambda: physics.free_fall(two, [[0.0, 0.0]], ["joint2"]), ftpin.PhysicsError),
        (lambda: physics.free_fall(two, [0.0], ["joint2"]), ftpin.ConfigurationError),
        (lambda: physics.free_fall(two, [0.0, 0.0], []), ftpin.FailureSetError),
        (lambda: physics.free_fall(two, [0, 0], [1], locked=[1]), ftpin.FailureSetError),
        (lambda: physics.free_fall(two, [0, 0], ["shoulder"]), ftpin.UnknownJointError),
        (lambda: physics.free_fall(two, [0, 0], [1], (0, 0, math.nan)), ftpin.PhysicsError),
        (lambda: physics.free_fall(None, [0, 0], [1]), ftpin.FtpinError),
    ):
        with pytest.raises(error) as info:
            call()
        assert "\n" not in str(info.value)


def test_continuous_and_prismatic_joints_under_a_tilted_gravity() -> None:
    """A random 7-joint arm with a continuous (nq = 2) and a prismatic joint, gravity along a
    random direction: initial accelerations from ABA on Pinocchio's own model of the URDF,
    and the energy the fall conserves (angles carried through cos, sin)."""
    xml = random_mixed_urdf(3)
    arm = ftpin.Arm.from_urdf(xml, tip="tool")
    assert arm.joint_types[2] == "continuous" and arm.joint_types[4] == "prismatic"
    gravity = np.array([3.0, -4.0, -8.0])
    model = pin.buildModelFromXML(xml)
    model.gravity = pin.Motion(gravity, np.zeros(3))
    data = model.createData()
    q = np.array([0.3, -0.5, -3.0, 0.8, 0.1, -1.0, 0.6])  # joint 3 swings through +-pi
    qp = np.r_[q[:2], np.cos(q[2]), np.sin(q[2]), q[3:]]
    z = np.zeros(7)
    tau = pin.rnea(model, data, qp, z, z).copy()
    free = [2, 5]
    tau[free] = 0.0
    fall = physics.free_fall(arm, q, free, gravity, distance=math.inf, horizon=0.3)
    np.testing.assert_allclose(fall.qdd, pin.aba(model, data, qp, z, tau), rtol=1e-9, atol=1e-9)
    hold = physics.holding_torques(arm, q, gravity=gravity, effort=np.ones(7))
    np.testing.assert_allclose(hold.torque, pin.rnea(model, data, qp, z, z), rtol=1e-10, atol=1e-10)
    energy = []
    for qk, vk in zip(fall.q, fall.v, strict=True):
        qk_p = np.r_[qk[:2], np.cos(qk[2]), np.sin(qk[2]), qk[3:]]
        T = pin.computeKineticEnergy(model, data, qk_p, vk)
        V = pin.computePotentialEnergy(model, data, qk_p)
        energy.append(T + V - tau @ (qk - q))  # the continuous joint carries no torque
    assert fall.stop == "horizon" and np.abs(fall.v).max() > 0.5
    assert fall.q[:, 2].max() > 3.0 and fall.q[:, 2].min() < -3.1  # through the seam
    assert np.ptp(energy) < 1e-8


def test_a_fall_of_an_arm_with_a_mimic_joint_against_the_uncoupled_model() -> None:
    """The mimic arm of test_mimic (its follower wrist_pitch = -elbow + 0.1, coupled in the
    model, which Pinocchio's aba refuses): the fall against the model built without the
    coupling, whose constrained equations (T v the full velocity, Tᵀ H T q'' = τ − Tᵀ b) are
    integrated by scipy's DOP853."""
    from test_mimic import _T, Q, _full, seven_joint_urdf

    arm = ftpin.Arm.from_urdf(seven_joint_urdf(), tip="tool")
    plain = pin.buildModelFromXML(seven_joint_urdf())
    data, T, tool = plain.createData(), _T(), plain.getFrameId("tool")
    free = [2]  # elbow, the leader: it carries the follower
    tau = T.T @ pin.computeGeneralizedGravity(plain, data, _full(Q))
    tau[free] = 0.0

    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        q, v = y[:6], y[6:]
        H = pin.crba(plain, data, _full(q))
        H = np.triu(H) + np.triu(H, 1).T
        b = pin.nonLinearEffects(plain, data, _full(q), T @ v)
        return np.concatenate([v, np.linalg.solve(T.T @ H @ T, tau - T.T @ b)])

    def position(q: np.ndarray) -> np.ndarray:
        pin.framesForwardKinematics(plain, data, _full(q))
        return data.oMf[tool].translation.copy()

    p0, d = position(Q), 0.05

    def moved(_t: float, y: np.ndarray) -> float:
        return float(np.linalg.norm(position(y[:6]) - p0)) - d

    moved.terminal = True  # type: ignore[attr-defined]
    fall = physics.free_fall(arm, Q, free, distance=d)
    np.testing.assert_allclose(fall.qdd, rhs(0.0, np.r_[Q, np.zeros(6)])[6:], rtol=1e-10)
    ref = solve_ivp(rhs, (0, 1), np.r_[Q, np.zeros(6)], "DOP853", events=moved, rtol=1e-12,
                    atol=1e-12)  # fmt: skip
    assert fall.stop == "distance" and fall.time == pytest.approx(ref.t_events[0][0], abs=1e-9)
    assert abs(fall.qdd[2]) > 1.0  # the leader falls
