"""ftpin.physics: holding torques, arrest and the velocity jump (docs/theory.md §9.1, §9.3,
§9.4), each checked against a computation ftpin does not make: closed forms of planar rod
arms under gravity (written out here), Pinocchio's RNEA and ABA called directly (on the full
URDF model, with the held joints), brute force over the torque box, Pinocchio's frame
velocities and finite differences. Free fall is in tests/test_free_fall.py."""

from __future__ import annotations

from itertools import combinations, product
from math import comb

import numpy as np
import pinocchio as pin
import pytest
from _robots import planar_3r_closed_form

import ftpin
from ftpin import physics
from ftpin.robots import planar_3r_urdf

G = 9.81
IN_PLANE = (0.0, -G, 0.0)  # gravity along -y: the planar rod arms (joints about z) hang in it


def rod_arm(lengths: tuple[float, ...], mass: float = 3.0) -> ftpin.Arm:
    """A planar arm of uniform rods (links along x, joints about z, effort limits 100 N m)."""
    return ftpin.Arm.from_urdf(planar_3r_urdf(lengths, mass), tip="tool")


def rod_gravity(q: np.ndarray, lengths: tuple[float, ...], mass: float) -> np.ndarray:
    """Holding torques of the rod arm under gravity g along -y, by hand: tau_i = m g times the
    sum over the links k >= i of the horizontal distance from joint i to the centre of k
    (the m g l cos(theta) sums)."""
    phi = np.cumsum(q)
    L = np.asarray(lengths)
    joints_x = np.concatenate([[0.0], np.cumsum(L * np.cos(phi))])
    centres_x = joints_x[:-1] + 0.5 * L * np.cos(phi)
    return np.array([mass * G * np.sum(centres_x[i:] - joints_x[i]) for i in range(len(L))])


# --------------------------------------------------------------------------- holding torques
def test_holding_torques_of_a_rod_arm_are_the_m_g_l_cos_sums() -> None:
    lengths, mass = (1.0, 0.8, 0.5), 3.0
    arm = rod_arm(lengths, mass)
    Q = np.random.default_rng(1).uniform(-3, 3, (50, 3))
    h = physics.holding_torques(arm, Q, gravity=IN_PLANE)
    expected = np.array([rod_gravity(q, lengths, mass) for q in Q])
    np.testing.assert_allclose(h.torque, expected, rtol=1e-12, atol=1e-12)
    # the vertical 2R of docs/theory.md §9 written out: tau2 = g m l2/2 cos(t1 + t2)
    two = rod_arm((0.7, 0.4), 2.0)
    t1, t2 = 0.3, -1.1
    tau = physics.holding_torques(two, [t1, t2], gravity=IN_PLANE).torque
    assert tau[1] == pytest.approx(G * 2.0 * 0.2 * np.cos(t1 + t2), rel=1e-12)
    assert tau[0] == pytest.approx(
        G * (2.0 * 0.35 * np.cos(t1) + 2.0 * (0.7 * np.cos(t1) + 0.2 * np.cos(t1 + t2))), rel=1e-12
    )


def test_default_gravity_is_minus_z_so_a_horizontal_arm_needs_no_torque() -> None:
    arm = rod_arm((1.0, 0.8, 0.5))
    h = physics.holding_torques(arm, [0.4, -0.2, 1.0])
    np.testing.assert_allclose(h.torque, 0.0, atol=1e-12)
    assert h.holding_margin == pytest.approx(1.0, abs=1e-12) and bool(h.holds)
    np.testing.assert_array_equal(physics.check_gravity(None), [0.0, 0.0, -9.81])


def test_panda_holding_torques_are_rnea_of_the_full_model_with_its_fingers(panda) -> None:
    """Gravity acts on every link: the fingers (held joints, one a mimic) load the arm."""
    Q = panda.sample(20, seed=3)
    h = physics.holding_torques(panda, Q)
    full = panda.full_model
    data = full.createData()
    cols = [full.joints[full.getJointId(j)].idx_v for j in panda.joint_names]
    fingers = [j for j in full.names[1:] if j not in panda.joint_names]
    assert fingers == ["panda_finger_joint1", "panda_finger_joint2"]
    no_fingers = full.copy()
    for j in fingers:  # the same model with massless fingers
        no_fingers.inertias[full.getJointId(j)] = pin.Inertia.Zero()
    expected, lighter = [], []
    for q in Q:
        qf = full_configuration(panda, q)
        zero = np.zeros(full.nv)
        expected.append(pin.rnea(full, data, qf, zero, zero)[cols])
        lighter.append(pin.rnea(no_fingers, no_fingers.createData(), qf, zero, zero)[cols])
    np.testing.assert_allclose(h.torque, expected, rtol=1e-10, atol=1e-10)
    assert np.max(np.abs(h.torque - np.array(lighter))) > 0.1  # the fingers weigh 2 x 15 g
    # the effort limits are the URDF's (Pinocchio's own reading of it)
    np.testing.assert_array_equal(h.effort, full.effortLimit[cols])


def full_configuration(arm: ftpin.Arm, q: np.ndarray) -> np.ndarray:
    """The full URDF model's configuration: the held joints at the arm's held values, the
    arm joints at ``q`` (continuous joints as cos, sin)."""
    full, qf = arm.full_model, arm.q_full_ref.copy()
    for k, j in enumerate(arm.joint_names):
        jm = full.joints[full.getJointId(j)]
        qf[jm.idx_q : jm.idx_q + jm.nq] = (np.cos(q[k]), np.sin(q[k])) if jm.nq == 2 else q[k]
    return qf


@pytest.mark.parametrize("name", ftpin.robots.known_robots())
def test_holding_torques_of_every_known_arm_are_rnea_of_its_whole_urdf(name) -> None:
    """Held joints included: Baxter's left arm holds 12 other joints of its URDF still, the
    Panda its two fingers, the Z1 and the SO-101 their grippers."""
    arm = ftpin.Arm.from_example(name)
    Q = arm.sample(4, seed=2)
    h = physics.holding_torques(arm, Q)
    full = arm.full_model
    data = full.createData()
    cols = [full.joints[full.getJointId(j)].idx_v for j in arm.joint_names]
    z = np.zeros(full.nv)
    for q, tau in zip(Q, h.torque, strict=True):
        np.testing.assert_allclose(
            tau, pin.rnea(full, data, full_configuration(arm, q), z, z)[cols], atol=1e-10
        )


def test_margins_limits_and_locked_joints() -> None:
    lengths, mass = (0.7, 0.4), 2.0
    arm = rod_arm(lengths, mass)
    q = np.array([0.2, 0.5])
    tau = rod_gravity(q, lengths, mass)
    effort = np.array([0.5 * abs(tau[0]), 100.0])  # the shoulder cannot hold
    h = physics.holding_torques(arm, q, gravity=IN_PLANE, effort=effort)
    np.testing.assert_allclose(h.margin, effort - np.abs(tau), rtol=1e-12)
    assert h.within.tolist() == [False, True] and not bool(h.holds)
    assert h.holding_margin == pytest.approx(1 - abs(tau[0]) / effort[0], rel=1e-12)
    # locked: the same torques (a lock at rest changes none); the brake's is not judged
    b = physics.holding_torques(arm, q, locked=["joint1"], gravity=IN_PLANE, effort=effort)
    np.testing.assert_array_equal(b.torque, h.torque)
    assert b.healthy == (1,) and b.locked == (0,) and bool(b.holds)
    assert b.holding_margin == pytest.approx(1 - abs(tau[1]) / 100.0, rel=1e-12)


def test_batch_equals_single_configurations(panda) -> None:
    Q = panda.sample(7, seed=4)
    batch = physics.holding_torques(panda, Q, locked=[1, 3])
    for k, q in enumerate(Q):
        one = physics.holding_torques(panda, q, locked=[1, 3])
        np.testing.assert_array_equal(one.torque, batch.torque[k])
        assert one.holding_margin == batch.holding_margin[k] and one.holds == batch.holds[k]
    assert np.array_equal(batch.holds, batch.holding_margin >= 0)


# --------------------------------------------------------------------------- arrest
def test_arrest_of_a_2r_is_the_closed_form_interval() -> None:
    """Joint 2 free, joint 1 within 100 N m: q2'' in c +- r from the 2 x 2 equations."""
    lengths, mass = (0.7, 0.4), 2.0
    arm = rod_arm(lengths, mass)
    for q in ([0.2, 0.5], [-1.0, 2.0], [1.3, -0.4]):
        q = np.array(q)
        H = planar_3r_closed_form(q, lengths, mass)[2]
        g = rod_gravity(q, lengths, mass)
        det = H[0, 0] * H[1, 1] - H[0, 1] ** 2
        c = -(-H[0, 1] * g[0] + H[0, 0] * g[1]) / det  # -(H^-1 g)_2
        r = abs(H[0, 1]) / det * 100.0
        a = physics.arrest(arm, q, "joint2", gravity=IN_PLANE)
        assert a.lower[0] == pytest.approx(c - r, rel=1e-10)
        assert a.upper[0] == pytest.approx(c + r, rel=1e-10)
        assert bool(a.arrestable[0]) == (c - r < 0 < c + r)


def test_arrest_bounds_are_the_extremes_over_the_torque_box(panda) -> None:
    """Brute force: Pinocchio's ABA at every vertex of the healthy torques' box (the bounds
    of an affine function over a box are at its vertices), on the full arm model and on
    Pinocchio's reduced model with a joint locked."""
    effort = panda.full_model.effortLimit[panda.velocity_columns]
    q = panda.sample(1, seed=5)[0]
    qp = panda.to_pinocchio(q)
    for free, locked in (((1,), ()), ((3, 5), (0,))):
        model = panda.model
        keep = [k for k in range(7) if k not in locked]
        if locked:
            model = pin.buildReducedModel(panda.model, [k + 1 for k in locked], qp)
        data = model.createData()
        qr = qp[keep]  # revolute joints only: q has one entry per joint
        healthy = [k for k in keep if k not in free]
        acc = []
        for signs in product((-1.0, 1.0), repeat=len(healthy)):
            tau = np.zeros(len(keep))
            for s, k in zip(signs, healthy, strict=True):
                tau[keep.index(k)] = s * effort[k]
            acc.append(pin.aba(model, data, qr, np.zeros(len(keep)), tau))
        acc = np.array(acc)[:, [keep.index(f) for f in free]]
        a = physics.arrest(panda, q, free, locked=locked)
        np.testing.assert_allclose(a.lower, acc.min(axis=0), rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(a.upper, acc.max(axis=0), rtol=1e-9, atol=1e-9)


def test_the_free_fall_acceleration_lies_in_the_arrest_interval(panda) -> None:
    """Holding torques within the limits are one choice of tau_A: free_fall's q_f'' (the
    healthy joints keep g_A) must lie in [lower, upper]."""
    q = panda.q_ref
    a = physics.arrest(panda, q, ["panda_joint2"])
    fall = physics.free_fall(panda, q, ["panda_joint2"], distance=np.inf, horizon=0.01)
    assert a.lower[0] < fall.qdd[1] < a.upper[0]


def test_a_joint_without_coupling_cannot_be_arrested() -> None:
    """Every joint free: nothing can act on the free joint (r = 0); the interval is one
    point, the fall with the motors off."""
    arm = rod_arm((0.7, 0.4), 2.0)
    a = physics.arrest(arm, [0.2, 0.5], ["joint1", "joint2"], gravity=IN_PLANE)
    np.testing.assert_array_equal(a.lower, a.upper)
    assert not a.arrestable.any()


# --------------------------------------------------------------------------- velocity jump
def test_velocity_jump_is_the_lost_tool_velocity_from_pinocchio(panda) -> None:
    rng = np.random.default_rng(6)
    Q = panda.sample(5, seed=6)
    V = rng.normal(size=(5, 7))
    jump = physics.velocity_jump(panda, Q, V, failures=2)
    pairs = tuple(combinations(range(7), 2))
    assert jump.sets == tuple((k,) for k in range(7)) + pairs and jump.jump.shape == (5, 28, 6)
    model, data = panda.model, panda.model.createData()
    ref = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def tool_velocity(q: np.ndarray, v: np.ndarray) -> np.ndarray:
        pin.forwardKinematics(model, data, panda.to_pinocchio(q), v)
        return pin.getFrameVelocity(model, data, panda.tip_id, ref).vector

    for k in range(5):
        before = tool_velocity(Q[k], V[k])
        for i, S in enumerate(jump.sets):
            after = V[k].copy()
            after[list(S)] = 0.0
            lost = before - tool_velocity(Q[k], after)
            np.testing.assert_allclose(jump.jump[k, i], lost, atol=1e-12)
        sizes = [np.linalg.norm(jump.jump[k, i, :3]) for i in range(28)]
        assert jump.worst()[k] == int(np.argmax(sizes))
        assert jump.size("angular")[k, 3] == pytest.approx(np.linalg.norm(jump.jump[k, 3, 3:]))


def test_velocity_jump_linear_part_by_finite_differences() -> None:
    """Delta v = d/dt p(q + t qdot_L) at t = 0, central differences on the tool position."""
    arm = rod_arm((1.0, 0.8, 0.5))
    q, qdot = np.array([0.3, -0.7, 1.1]), np.array([0.5, -1.2, 2.0])
    jump = physics.velocity_jump(arm, q, qdot, [["joint2"], ["joint1", "joint3"]])
    for i, S in enumerate(jump.sets):
        d = np.zeros(3)
        d[list(S)] = qdot[list(S)]
        e = 1e-6
        fd = (
            arm.tip_placement(q + e * d).translation - arm.tip_placement(q - e * d).translation
        ) / (2 * e)
        np.testing.assert_allclose(jump.jump[i, :3], fd, atol=1e-8)
    assert jump.set_names(1) == ("joint1", "joint3")
    # a single set, by name, and one configuration
    one = physics.velocity_jump(arm, q, qdot, "joint2")
    np.testing.assert_array_equal(one.jump[0], jump.jump[0])
    assert physics.velocity_jump(arm, q, qdot, 1).sets == ((1,),)  # an index is a joint
    assert physics.velocity_jump(arm, q, qdot, [0, 2]).sets == ((0, 2),)
    assert physics.velocity_jump(arm, q, qdot).sets == ((0,), (1,), (2,))


# --------------------------------------------------------------------------- bad input
BAD_GRAVITY = ([0, 0], [0, np.nan, -9.81], [1, 2, np.inf], "down", [[0, 0, -9.81]])


@pytest.mark.parametrize("gravity", BAD_GRAVITY)
def test_bad_gravity_is_one_line_naming_it(panda, gravity) -> None:
    for call in (
        lambda: physics.holding_torques(panda, panda.q_ref, gravity=gravity),
        lambda: physics.arrest(panda, panda.q_ref, [1], gravity=gravity),
        lambda: physics.free_fall(panda, panda.q_ref, [1], gravity=gravity),
    ):
        with pytest.raises(ftpin.PhysicsError, match="gravity vector") as info:
            call()
        assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    ("effort", "named"),
    [
        ([87, 87, 87, 0, 12, 12, 12], "panda_joint4 (0)"),
        ([87, -1, 87, 87, 12, 12, np.nan], "panda_joint2 (-1), panda_joint7 (nan)"),
        ([87, 87], "7 values"),
        ("strong", "numbers"),
    ],
)
def test_bad_effort_limits_name_the_joints(panda, effort, named) -> None:
    for call in (
        lambda: physics.holding_torques(panda, panda.q_ref, effort=effort),
        lambda: physics.arrest(panda, panda.q_ref, [1], effort=effort),
    ):
        with pytest.raises(ftpin.ActuatorLimitError) as info:
            call()
        assert named in str(info.value) and "\n" not in str(info.value)
        assert isinstance(info.value, ftpin.PhysicsError) and info.value.kind == "effort"


def test_urdf_effort_limits_zero_or_missing_name_the_joints() -> None:
    xml = planar_3r_urdf((0.7, 0.4), 2.0).replace('effort="100"', 'effort="0"', 1)
    arm = ftpin.Arm.from_urdf(xml, tip="tool")
    with pytest.raises(ftpin.ActuatorLimitError, match=r"joint\(s\) joint1 \(0\)") as info:
        physics.holding_torques(arm, [0, 0])
    assert info.value.joints == ("joint1",)
    # a continuous joint may come without <limit>: its limits are missing
    xml = planar_3r_urdf((0.7, 0.4), 2.0)
    head, tail = xml.split('<joint name="joint2" type="revolute">', 1)
    tail = tail.replace(
        '<limit lower="-3.141592653589793" upper="3.141592653589793" effort="100" velocity="2"/>',
        "",
        1,
    )
    arm = ftpin.Arm.from_urdf(head + '<joint name="joint2" type="continuous">' + tail, tip="tool")
    with pytest.raises(
        ftpin.ActuatorLimitError, match=r"missing in the URDF for joint\(s\) joint2;"
    ):
        physics.arrest(arm, [0, 0], "joint1")
    # what the velocity limits (the weighted kinematic indices') read: 2 rad/s, or missing
    with pytest.raises(ftpin.ActuatorLimitError, match="velocity limits are missing"):
        physics.actuator_limits(arm, "velocity")
    np.testing.assert_array_equal(physics.actuator_limits(rod_arm((1.0,)), "velocity"), [2.0])
    with pytest.raises(ftpin.ActuatorLimitError, match="effort, velocity"):
        physics.actuator_limits(arm, "torque")


def test_bad_joint_sets_and_configurations(panda) -> None:
    q, ones = panda.q_ref, [1.0] * 7
    hold, arrest, jump = physics.holding_torques, physics.arrest, physics.velocity_jump
    cases = [
        (lambda: hold(panda, q, locked="elbow"), ftpin.UnknownJointError),
        (lambda: hold(panda, q, locked=range(7)), ftpin.FailureSetError),
        (lambda: hold(panda, [0.0] * 6), ftpin.ConfigurationError),
        (lambda: hold(panda, [np.nan] * 7), ftpin.ConfigurationError),
        (lambda: hold("panda", [0.0] * 7), ftpin.FtpinError),
        (lambda: arrest(panda, q, []), ftpin.FailureSetError),
        (lambda: arrest(panda, q, [1], locked=[1]), ftpin.FailureSetError),
        (lambda: arrest(panda, q, [9]), ftpin.UnknownJointError),
        (lambda: arrest(panda, q, [1, 1]), ftpin.FailureSetError),
        (lambda: jump(panda, q, [1.0] * 6), ftpin.ConfigurationError),
        (lambda: jump(panda, q, [np.nan] * 7), ftpin.ConfigurationError),
        (lambda: jump(panda, q, [ones]), ftpin.ConfigurationError),
        (lambda: jump(panda, q, ones, failures=0), ftpin.FailureSetError),
        (lambda: jump(panda, q, ones, failures=8), ftpin.FailureSetError),
        (lambda: jump(panda, q, ones, 7), ftpin.UnknownJointError),
        (lambda: jump(panda, q, ones, []), ftpin.FailureSetError),
        (lambda: jump(panda, q, ones, [[]]), ftpin.FailureSetError),
        (lambda: jump(panda, q, ones, [[1], 2]), ftpin.FailureSetError),
        (lambda: jump(panda, q, ones).size("total"), ftpin.FailureSetError),
    ]
    for call, error in cases:
        with pytest.raises(error) as info:
            call()
        assert "\n" not in str(info.value) and str(info.value)


def test_rates_of_the_wrong_length_say_what_is_valid(panda) -> None:
    with pytest.raises(ftpin.ConfigurationError) as info:
        physics.velocity_jump(panda, panda.q_ref, [1.0, 2.0])
    text = str(info.value)
    assert "(7,)" in text and "(2,)" in text and "panda_joint1" in text


def test_an_arm_without_inertia_is_refused_for_dynamics_only() -> None:
    arm = ftpin.Arm.from_urdf(planar_3r_urdf(with_inertia=False), tip="tool")
    with pytest.raises(ftpin.DynamicsUnavailableError):
        physics.holding_torques(arm, [0, 0, 0])
    with pytest.raises(ftpin.DynamicsUnavailableError):
        physics.arrest(arm, [0, 0, 0], [0])
    assert physics.velocity_jump(arm, [0, 0, 0], [1, 1, 1]).jump.shape == (3, 6)


def test_batches_are_bounded_before_work(panda, monkeypatch) -> None:
    import ftpin.physics.scenario as scenario

    monkeypatch.setattr(scenario, "MAX_PHYSICS_VALUES", 100)
    Q = np.tile(panda.q_ref, (15, 1))
    with pytest.raises(ftpin.limits.LimitError, match="MAX_PHYSICS_VALUES"):
        physics.holding_torques(panda, Q)  # 15 x 7 torques
    physics.holding_torques(panda, Q[:14])
    with pytest.raises(ftpin.limits.LimitError, match="MAX_PHYSICS_VALUES"):
        physics.arrest(panda, Q[:3], [1])  # 3 x 7 x 7 inertias
    with pytest.raises(ftpin.limits.LimitError, match="MAX_PHYSICS_VALUES"):
        physics.velocity_jump(panda, Q[:1], Q[:1], failures=2)  # (7 + 21) x 6 jumps
    assert (comb(7, 1) + comb(7, 2)) * 6 > 100 > 7 * 6
    physics.velocity_jump(panda, Q[:2], Q[:2])
