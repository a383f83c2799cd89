"""ftpin.Arm and ftpin.analyze against the dissertation's planar 3R, Pinocchio's reduced models
and ABA."""

from __future__ import annotations

from itertools import combinations

import numpy as np
import pinocchio as pin
import pytest
from _robots import planar_3r_urdf, random_arm_urdf

import ftpin
import ftpin.robots
from ftpin import indices as ix
from ftpin.errors import (
    ConfigurationError,
    DynamicsUnavailableError,
    FailureSetError,
    TaskError,
    UnknownFrameError,
    UnknownJointError,
    UnknownRobotError,
    UrdfError,
)


@pytest.fixture(scope="module")
def r3() -> ftpin.Arm:
    return ftpin.Arm.from_urdf(planar_3r_urdf(), tip="tool")


@pytest.fixture(scope="module")
def rand7() -> ftpin.Arm:
    return ftpin.Arm.from_urdf(random_arm_urdf(7, seed=3, prismatic=(2,)))


# ------------------------------------------------------------------ dissertation chapter 6
def test_planar3r_at_6_13(r3, dissertation):
    fig = dissertation["planar3r"]
    q = np.radians(fig["config_6_13_deg"])
    J = r3.jacobian(q, task="vx,vy")
    np.testing.assert_allclose(J, fig["J_6_14"], atol=1e-12)  # (6.14)
    report = ftpin.analyze(r3, q, task="vx,vy", failures=1)
    nJ = np.array(fig["nJ_6_15"])
    rho = [report.failure(locked=[f"joint{i}"]).relative_manipulability for i in (1, 2, 3)]
    np.testing.assert_allclose(rho, np.abs(nJ) / np.linalg.norm(nJ), atol=1e-12)  # (6.15)
    assert report.failure(locked=["joint3"]).fault_intolerant is True
    assert report.failure(locked=["joint1"]).fault_intolerant is False
    assert report.worst_case[1].joints == ("joint3",)
    assert report.worst_case[1].relative_manipulability == 0.0


def test_planar3r_dynamics_at_6_21(r3, dissertation):
    fig = dissertation["planar3r"]
    q = np.radians(fig["config_6_21_deg"])
    H = r3.inertia(q)
    np.testing.assert_allclose(H, fig["H_6_22"], atol=1e-6)  # (6.22), thin-rod inertias
    J = r3.jacobian(q, task="vx,vy")
    np.testing.assert_allclose(J, fig["J_6_23"], atol=1e-12)
    np.testing.assert_allclose(H @ np.array(fig["nJ_6_24"]), fig["HnJ_6_25"], atol=1e-6)
    report = ftpin.analyze(r3, q, task="vx,vy", failures=1)
    free3 = report.failure(free=["joint3"])
    locked3 = report.failure(locked=["joint3"])
    assert free3.dynamic_free == 0.0 and free3.fault_intolerant is True
    # physical (docs/theory.md §3 and §8)
    assert locked3.dynamic_locked == pytest.approx(0.004345, abs=5e-7)
    assert locked3.dynamic_locked_published == pytest.approx(0.011765, abs=5e-7)  # (6.20)


# ------------------------------------------------------------------ reduced model = column removal
@pytest.mark.parametrize("which", ["panda", "rand7"])
def test_locked_columns_equal_pinocchio_reduced_model(which, panda, rand7):
    arm = panda if which == "panda" else rand7
    rng = np.random.default_rng(1)
    for _ in range(3):
        q = arm.sample(1, seed=int(rng.integers(1 << 30)))[0]
        J = arm.jacobian(q)
        H = arm.inertia(q)
        for L in [(1,), (0, 4), (2, 5, 6)]:
            red = arm.locked([arm.joint_names[i] for i in L], q)
            A = [i for i in range(arm.n) if i not in L]
            assert red.joint_names == tuple(arm.joint_names[i] for i in A)
            qa = q[A]
            np.testing.assert_allclose(red.jacobian(qa), J[:, A], atol=1e-12)
            np.testing.assert_allclose(red.inertia(qa), H[np.ix_(A, A)], atol=1e-10)


def _zero_gravity(model: pin.Model) -> pin.Model:
    m = model.copy()
    m.gravity = pin.Motion.Zero()
    return m


@pytest.mark.parametrize("which", ["panda", "rand7"])
def test_dynamic_indices_agree_with_aba(which, panda, rand7):
    arm = panda if which == "panda" else rand7
    q = arm.sample(1, seed=5)[0]
    J = arm.jacobian(q, task="position")  # m = 3 so that two failures leave 5 >= m joints
    H = arm.inertia(q)
    v = np.zeros(arm.n)
    # locked joints 1 and 3: ABA on the reduced model maps torques of the active joints
    L = (1, 3)
    A = [i for i in range(arm.n) if i not in L]
    red = arm.locked([arm.joint_names[i] for i in L], q)
    model = _zero_gravity(red.model)
    data = model.createData()
    qp = red.to_pinocchio(q[A])
    cols = [pin.aba(model, data, qp, v[: len(A)], np.eye(len(A))[k]) for k in range(len(A))]
    M = J[:, A] @ np.array(cols).T  # J_A (H_AA)^-1 by simulation
    assert float(ix.dynamic_locked(J, H, L)) == pytest.approx(
        np.prod(np.linalg.svd(M, compute_uv=False)), rel=1e-8
    )
    # free-swinging joints 2 and 6: ABA on the full arm with zero torque on them
    F = (2, 6)
    A = [i for i in range(arm.n) if i not in F]
    model = _zero_gravity(arm.model)
    data = model.createData()
    qp = arm.to_pinocchio(q)
    cols = []
    for k in A:
        tau = np.zeros(arm.n)
        tau[k] = 1.0
        cols.append(pin.aba(model, data, qp, v, tau))
    M = J @ np.array(cols).T  # (J H^-1)[:, A] by simulation
    assert float(ix.dynamic_free(J, H, F)) == pytest.approx(
        np.prod(np.linalg.svd(M, compute_uv=False)), rel=1e-8
    )


@pytest.mark.parametrize("L,F", [((2, 5), (0, 4)), ((1,), (2, 6))])
def test_mixed_scenario_agrees_with_aba_on_the_locked_model(rand7, L, F):
    """Locked L and free-swinging F (the prismatic joint 2 among them): ABA on Pinocchio's
    reduced model with L locked, zero torque on F and a unit torque on each active joint gives
    the task accelerations J_R qdd_R, whose w is the mixed index (docs/theory.md §3)."""
    q = rand7.sample(1, seed=12)[0]
    names = rand7.joint_names
    rep = ftpin.analyze(
        rand7, q, task="position", locked=[names[i] for i in L], free=[names[i] for i in F]
    )
    red = rand7.locked([names[i] for i in L], q)
    R = [i for i in range(rand7.n) if i not in L]
    model = _zero_gravity(red.model)
    data = model.createData()
    qp = red.to_pinocchio(q[R])
    JR = red.jacobian(q[R], task="position")
    cols = []
    for k, i in enumerate(R):
        if i in F:
            continue
        tau = np.zeros(model.nv)
        tau[red.velocity_columns[k]] = 1.0
        cols.append(JR @ pin.aba(model, data, qp, np.zeros(model.nv), tau)[red.velocity_columns])
    expected = np.prod(np.linalg.svd(np.array(cols).T, compute_uv=False))
    assert rep.scenario is not None
    assert rep.scenario.dynamic_mixed == pytest.approx(expected, rel=1e-9)


def test_report_worst_case_is_brute_force_and_bound(rand7):
    q = rand7.sample(1, seed=9)[0]
    rep = ftpin.analyze(rand7, q, task="position", failures=3)
    J = rep.jacobian
    for f in (1, 2, 3):
        vals = {
            S: float(ix.reduced_manipulability(J, S)) / rep.manipulability
            for S in combinations(range(7), f)
        }
        worst = min(vals, key=vals.get)
        assert rep.worst_case[f].relative_manipulability == pytest.approx(vals[worst], abs=1e-9)
        assert rep.worst_case[f].joints == tuple(rand7.joint_names[i] for i in worst)
        assert rep.worst_case[f].relative_manipulability <= rep.worst_case[f].bound + 1e-12


def test_report_json_keys(panda):
    d = ftpin.analyze(panda, locked=["panda_joint4"], free=["panda_joint6"]).to_dict()
    for key in (
        "robot",
        "tip",
        "task",
        "joints",
        "q",
        "m",
        "n",
        "jacobian",
        "inertia",
        "manipulability",
        "min_singular_value",
        "condition_number",
        "dynamic_manipulability",
        "singular",
        "failures",
        "worst_case",
    ):
        assert key in d
    assert d["n"] == 7 and d["m"] == 6 and len(d["jacobian"]) == 6
    assert d["scenario"]["locked"] == ["panda_joint4"]
    assert d["scenario"]["free"] == ["panda_joint6"]
    assert "dynamic_mixed" in d["scenario"]
    single = next(f for f in d["failures"] if f["locked"] == ["panda_joint1"])
    assert {
        "reduced_manipulability",
        "relative_manipulability",
        "dynamic_locked",
        "dynamic_locked_published",
    } <= set(single)


def test_panda_has_seven_arm_joints_and_continuous_joints_take_angles(panda):
    assert panda.n == 7 and panda.joint_names[-1] == "panda_joint7"
    assert panda.model.nq == 7
    xml = planar_3r_urdf().replace('type="revolute"', 'type="continuous"', 1)
    arm = ftpin.Arm.from_urdf(xml)
    assert arm.model.nq == 4 and arm.n == 3
    q = np.array([0.7, 0.2, -0.4])
    np.testing.assert_allclose(arm.from_pinocchio(arm.to_pinocchio(q)), q)
    ref = ftpin.Arm.from_urdf(planar_3r_urdf())
    np.testing.assert_allclose(arm.jacobian(q), ref.jacobian(q), atol=1e-12)


def test_default_tip_is_last_frame_of_longest_chain():
    arm = ftpin.Arm.from_urdf(planar_3r_urdf())
    assert arm.tip == "tool"


def test_singular_reference_warns(r3):
    with pytest.warns(ftpin.FtpinWarning, match="singular"):
        rep = ftpin.analyze(r3, task="vx,vy")
    assert rep.singular and rep.manipulability == 0.0
    assert np.isnan(rep.worst_case[1].relative_manipulability)


# ------------------------------------------------------------------ bad input
def test_bad_robot_and_files(tmp_path):
    with pytest.raises(UnknownRobotError, match="panda"):
        ftpin.Arm.load("no_such_robot")
    with pytest.raises(UrdfError, match=r"missing\.urdf"):
        ftpin.Arm.from_urdf(tmp_path / "missing.urdf")
    bad = tmp_path / "bad.urdf"
    bad.write_text("this is not xml")
    with pytest.raises(UrdfError):
        ftpin.Arm.from_urdf(bad)
    with pytest.raises(UrdfError, match="link3"):
        ftpin.Arm.from_urdf(
            planar_3r_urdf().replace('<child link="link3"/>', '<child link="nolink"/>')
        )


def test_bad_tip_lists_frames():
    with pytest.raises(UnknownFrameError, match="link2") as err:
        ftpin.Arm.from_urdf(planar_3r_urdf(), tip="nope")
    assert "tool" in err.value.available


def test_bad_joints_configurations_and_failures(r3, panda):
    with pytest.raises(UnknownJointError, match="joint1, joint2, joint3"):
        ftpin.analyze(r3, np.zeros(3), task="vx,vy", locked=["elbow"])
    with pytest.raises(UnknownJointError, match="not an actuated joint"):
        ftpin.analyze(panda, locked=["panda_finger_joint1"])
    with pytest.raises(FailureSetError, match="both locked and free"):
        ftpin.analyze(panda, locked=["panda_joint2"], free=["panda_joint2"])
    with pytest.raises(ConfigurationError, match="3 joints"):
        r3.jacobian(np.zeros(4))
    with pytest.raises(ConfigurationError, match="NaN"):
        r3.jacobian([0.0, np.nan, 0.0])
    with pytest.raises(ConfigurationError, match="row 1"):
        r3.jacobian([[0.0, 0.0, 0.0], [np.inf, 0.0, 0.0]])
    with pytest.warns(ftpin.FtpinWarning, match="joint2"):
        r3.jacobian([0.0, 4.0, 0.0])
    with pytest.raises(FailureSetError, match=r"1\.\.3"):
        ftpin.analyze(r3, np.radians([0, 30, -60]), task="vx,vy", failures=4)
    with pytest.raises(FailureSetError, match=r"1\.\.3"):
        ftpin.analyze(r3, np.radians([0, 30, -60]), task="vx,vy", failures=0)
    with pytest.raises(TaskError, match="vq"):
        ftpin.analyze(r3, np.radians([0, 30, -60]), task="vx,vq")


def test_massless_robot_is_kinematic_only():
    arm = ftpin.Arm.from_urdf(planar_3r_urdf(with_inertia=False))
    assert not arm.has_dynamics
    rep = ftpin.analyze(arm, np.radians([0, 30, -60]), task="vx,vy")
    assert rep.dynamic_manipulability is None and rep.dynamics_unavailable
    assert rep.failure(locked=["joint3"]).relative_manipulability == 0.0
    with pytest.raises(DynamicsUnavailableError, match="planar3r"):
        arm.inertia(np.zeros(3))
    with pytest.raises(DynamicsUnavailableError):
        ftpin.analyze(arm, np.zeros(3), task="vx,vy", dynamics=True)


def test_negative_mass_refused_naming_the_link():
    xml = planar_3r_urdf().replace('<mass value="10.0"/>', '<mass value="-1"/>', 1)
    arm = ftpin.Arm.from_urdf(xml)
    assert not arm.has_dynamics and "link1" in (arm.dynamics_problem or "")
    with pytest.raises(DynamicsUnavailableError, match="link1"):
        arm.inertia(np.zeros(3))


def test_joint_sets_take_one_name_and_name_repeats(r3):
    # one name is one joint, not its characters; the reduced model is Pinocchio's
    one = r3.locked("joint2", np.radians([0, 30, -60]))
    assert one.joint_names == ("joint1", "joint3")
    assert r3.joint_indices("joint3") == (2,) and r3.joint_indices(1) == (1,)
    with pytest.raises(FailureSetError, match=r"named twice in \['joint1', 'joint1'\]"):
        r3.joint_indices(j for j in ("joint1", "joint1"))


def test_one_joint_arm_and_a_single_limit_warning(capsys):
    # one revolute joint about z, tool 1 m along x: J = [[0], [1]] for task vx,vy at q = 0
    xml = ftpin.robots.planar_3r_urdf(lengths=(1.0,))
    arm = ftpin.Arm.from_urdf(xml)
    assert arm.n == 1
    np.testing.assert_allclose(arm.jacobian([0.0], "vx,vy"), [[0.0], [1.0]], atol=1e-12)
    assert arm.inertia([0.0]).shape == (1, 1)
    assert arm.inertia([0.0])[0, 0] == pytest.approx(10.0 / 3.0)  # thin rod about its end
    with pytest.warns(ftpin.FtpinWarning) as record:
        ftpin.analyze(ftpin.Arm.from_urdf(planar_3r_urdf()), [0.0, 4.0, 0.0], task="vx,vy")
    assert len([w for w in record if "limits" in str(w.message)]) == 1


def test_urdf_by_path_finds_its_package_for_meshes():
    # example-robot-data's share/example-robot-data/package.xml makes "share" the package dir
    robot = ftpin.robots.example_robot("panda")
    arm = ftpin.Arm.from_urdf(robot.urdf_path, tip="panda_hand_tcp")
    assert robot.package_dir.resolve() in [p.resolve() for p in arm.package_dirs]
    from ftpin.io.urdf.meshes import check_mesh

    uri = "package://example-robot-data/robots/panda_description/meshes/visual/link0.dae"
    assert check_mesh(uri, urdf_dir=arm.urdf_path.parent, package_dirs=arm.package_dirs).ok


def test_wrong_types_raise_ftpin_errors(r3):
    """Wrong argument types give an FtpinError naming the argument, never a Boost.Python
    ArgumentError, an AttributeError or a TypeError."""
    cases = [
        (lambda: ftpin.Arm.from_urdf(planar_3r_urdf(), tip=5), "tip .* must be a string"),
        (lambda: ftpin.Arm.from_urdf(planar_3r_urdf(), reference=3), "reference .* string"),
        (lambda: ftpin.Arm.from_example(5), "unknown robot '5'"),
        (lambda: ftpin.Arm.from_example(None), "unknown robot 'None'"),
        (lambda: ftpin.Arm.from_example("planar3r", tip=1.5), "tip .* must be a string"),
        (lambda: r3.joint_indices(None), "names or column indices"),
        (lambda: r3.joint_indices(["joint1", 1.5]), "1.5"),
        (lambda: r3.sample(3, rng=5), "numpy.random.Generator"),
        (lambda: r3.sample(3, seed=-1), "non-negative integer; got -1"),
        (lambda: r3.sample(3, seed=2.5), "non-negative integer; got 2.5"),
        (lambda: ftpin.analyze(r3, task=123), "got 123 of type int"),
    ]
    for call, message in cases:
        with pytest.raises(ftpin.FtpinError, match=message):
            call()


def test_a_reference_the_robot_does_not_have_is_refused():
    with pytest.raises(ftpin.FtpinError, match=r"no reference 'nope' for 'planar3r'.*0.0, 30.0"):
        ftpin.Arm.from_example("planar3r", reference="nope")
    with pytest.raises(ftpin.FtpinError, match=r"no group_state 'nope' .* available: default"):
        ftpin.Arm.from_example("panda", reference="nope")
    with pytest.raises(ftpin.FtpinError, match=r"no group_state 'nope' in \(no SRDF\)"):
        ftpin.Arm.from_example("ur5", reference="nope")


def test_load_refuses_keywords_its_constructor_does_not_take(tmp_path) -> None:
    # Arm.load passed them on: Arm.from_example() got an unexpected keyword argument 'srdf'
    with pytest.raises(ftpin.FtpinError, match=r"takes tip, reference, hold; not \['srdf'\]"):
        ftpin.Arm.load("planar3r", srdf="arm.srdf")
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(planar_3r_urdf())
    with pytest.raises(
        ftpin.FtpinError, match=r"srdf, reference, package_dirs, name, hold, xacro_args; not"
    ):
        ftpin.Arm.load(str(urdf), bogus=1)
    assert ftpin.Arm.load(str(urdf), "tool", name="mine").name == "mine"


def test_from_urdf_refuses_package_dirs_and_srdf_of_the_wrong_type(tmp_path) -> None:
    # a string was iterated as one folder per character; None items, an int and srdf=5
    # escaped as TypeError
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(planar_3r_urdf())
    for bad, match in (
        (str(tmp_path), "package_dirs must be a list of folders"),
        (5, "package_dirs must be a list of folders"),
        ([None], "package_dirs items must be folder paths"),
    ):
        with pytest.raises(ftpin.FtpinError, match=match):
            ftpin.Arm.from_urdf(urdf, package_dirs=bad)  # type: ignore[arg-type]
    with pytest.raises(ftpin.FtpinError, match=r"SRDF path must be a str or os\.PathLike"):
        ftpin.Arm.from_urdf(urdf, srdf=5)  # type: ignore[arg-type]
    arm = ftpin.Arm.from_urdf(urdf, package_dirs=(tmp_path,))
    assert arm.package_dirs[0] == tmp_path
