"""ftpin.pink.FaultToleranceTask: its Jacobian against finite differences of its measure on the
full Panda model (fingers included), and pink.solve_ik with a FrameTask and this task."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import ftpin
from ftpin.robots import example_robot

pink = pytest.importorskip("pink")
from pink.tasks import FrameTask, PostureTask  # noqa: E402

from ftpin.pink import FaultToleranceTask  # noqa: E402

TIP = "panda_hand_tcp"


@pytest.fixture(scope="module")
def model() -> pin.Model:
    return pin.buildModelFromUrdf(str(example_robot("panda").urdf_path))


def _configuration(model, q7):
    q = pin.neutral(model)
    q[:7] = q7
    return pink.Configuration(model, model.createData(), q)


@pytest.mark.parametrize("measure", ["relative", "sigma"])
@pytest.mark.parametrize("task", ["spatial", "position"])
def test_jacobian_is_the_derivative_of_the_smooth_measure(model, measure, task):
    arm = ftpin.Arm.from_example("panda")
    ft = FaultToleranceTask(TIP, failures=1, measure=measure, task=task)
    h = 1e-5
    for q7 in arm.sample(3, rng=np.random.default_rng(5)):
        conf = _configuration(model, q7)
        J = ft.compute_jacobian(conf)
        assert J.shape == (1, model.nv) and np.all(J[0, 7:] == 0)  # fingers are off the path

        def smooth(dq, q0=conf.q):
            q = pin.integrate(model, q0, dq)
            return ft.evaluate(pink.Configuration(model, model.createData(), q))[0].smooth

        g = np.array([(smooth(h * e) - smooth(-h * e)) / (2 * h) for e in np.eye(model.nv)])
        assert np.abs(J[0] - g).max() <= 1e-5 * np.abs(g).max() + 1e-10
        # the value is ftpin's own, on the arm model
        ref = ftpin.motion.measure_values(arm.jacobian(q7, task=task), measure, 1).min()
        assert ft.measure(conf) == pytest.approx(ref, rel=1e-9)
        assert ft.compute_error(conf).tolist() == [-0.1]


def _solve(model, start, measure="relative", with_ft=True, steps=150):
    """(measure before, after, tool drift [m]) of pink.solve_ik holding the tool from start."""
    conf = _configuration(model, start)
    ee = FrameTask(TIP, position_cost=1.0, orientation_cost=1.0)
    ee.set_target(conf.get_transform_frame_to_world(TIP))
    post = PostureTask(cost=1e-3)
    post.set_target(conf.q)
    ft = FaultToleranceTask(TIP, failures=1, measure=measure, rate=0.01, cost=0.1)
    tasks = [ee, post, ft] if with_ft else [ee, post]
    before = ft.measure(conf)
    for _ in range(steps):
        v = pink.solve_ik(conf, tasks, dt=0.01, solver="daqp")
        conf.integrate_inplace(v, 0.01)
    err = np.linalg.norm(
        conf.get_transform_frame_to_world(TIP).translation
        - ee.transform_target_to_world.translation
    )
    return before, ft.measure(conf), float(err)


def test_solve_ik_with_a_frame_task_raises_the_fault_tolerance(model):
    start = np.array([0.3, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5])
    before, after, err = _solve(model, start)
    _, plain, _ = _solve(model, start, with_ft=False)
    assert after > before + 0.04 and after > plain + 0.04  # 0.006 -> 0.063 measured
    assert err < 1e-3  # the frame task holds the tool while the arm moves in its null space


@pytest.mark.parametrize("measure", ["relative", "sigma"])
def test_the_task_leaves_a_fault_intolerant_posture(model, measure):
    # at the Panda's planar reference posture three joints are fault-intolerant (measure 0,
    # not differentiable): the one-sided ascent direction moves the arm off it
    start = ftpin.Arm.from_example("panda").q_ref
    before, after, err = _solve(model, start, measure, steps=50)
    assert before == 0.0 and after > 0.01 and err < 1e-3


def test_bad_frame_and_failures(model):
    conf = _configuration(model, np.zeros(7))
    with pytest.raises(ftpin.UnknownFrameError, match="no_such_frame"):
        FaultToleranceTask("no_such_frame").compute_jacobian(conf)
    with pytest.raises(ftpin.FailureSetError, match=r"1\.\.6"):
        FaultToleranceTask(TIP, failures=7).compute_jacobian(conf)
    with pytest.raises(ftpin.FtpinError, match="unknown measure"):
        FaultToleranceTask(TIP, measure="size")
