"""Realising equally fault-tolerant designs as arms, measured in Pinocchio on the emitted URDF."""

from __future__ import annotations

from math import sqrt

import numpy as np
import pinocchio as pin
import pytest

from ftpin.design import constructions as con
from ftpin.design import design_arm, equal_ft_design, line_residuals, measure_urdf, realize_jacobian
from ftpin.errors import DesignError, OutputExistsError
from ftpin.indices import relative_manipulabilities
from ftpin.io.urdf.emit import from_dh
from ftpin.io.urdf.links import LinkTubes


@pytest.mark.parametrize("kind", ["position", "orientation"])
def test_m3_on_emitted_urdf(tmp_path, kind):
    d = equal_ft_design(3, kind=kind)
    assert d.realized and d.n == 6
    urdf, _srdf = d.write(tmp_path / f"{kind}.urdf")
    rho1 = measure_urdf(urdf, kind, 1)
    rho2 = measure_urdf(urdf, kind, 2)
    assert rho1.shape == (6,) and rho2.shape == (15,)
    assert np.allclose(rho1, 1 / sqrt(2), atol=1e-6)
    assert np.allclose(rho2, 1 / sqrt(5), atol=1e-6)
    with pytest.raises(OutputExistsError):
        d.write(tmp_path / f"{kind}.urdf")
    d.write(tmp_path / f"{kind}.urdf", force=True)


def test_m5_n10_on_emitted_urdf(tmp_path):
    from ftpin.arm import Arm

    d = equal_ft_design(5)
    assert d.task.rows == ("vx", "vy", "vz", "wx", "wy")
    assert d.realized and d.n == 10
    urdf, _ = d.write(tmp_path / "arm10.urdf")
    rho2 = measure_urdf(urdf, "vx,vy,vz,wx,wy", 2)
    assert rho2.shape == (45,)
    assert np.allclose(rho2, sqrt(10 / 45), atol=1e-6)
    assert sqrt(10 / 45) == pytest.approx(0.4714, abs=1e-4)
    arm = Arm.from_urdf(urdf)
    J6 = arm.jacobian(arm.q_ref)
    assert np.max(line_residuals(J6)) < 1e-9  # Pinocchio's columns are joint lines
    assert np.allclose(J6, d.jacobian, atol=1e-9)


def test_clebsch_revolute_search_finds_only_degenerate_solutions():
    J0 = con.task_jacobian_from_null_space(con.etf_null_space(6, 16))
    assert np.allclose(relative_manipulabilities(J0, 2), sqrt(45 / 120), atol=1e-12)
    r = realize_jacobian(J0, "spatial", restarts=2)
    assert not r.found and "degenerate" in r.message
    d = equal_ft_design(6, joint_types="revolute", restarts=2)
    assert d.exists is not None and d.exists.exists
    assert d.value == pytest.approx(sqrt(45 / 120), abs=1e-12)
    assert not d.realized and d.table is None
    assert "no realisation found" in d.notes[-1]
    with pytest.raises(DesignError, match="not realised"):
        d.write("never_written.urdf")


def test_clebsch_mixed_arm_on_emitted_urdf(tmp_path):
    from ftpin.arm import Arm

    d = equal_ft_design(6, restarts=2)  # auto: revolute fails, 4 P + 12 R succeeds
    assert d.realized and d.table is not None
    assert d.table.joint_types == "PPPP" + "R" * 12
    urdf, _ = d.write(tmp_path / "clebsch.urdf")
    rho2 = measure_urdf(urdf, "spatial", 2)
    assert rho2.shape == (120,)
    assert np.allclose(rho2, sqrt(45 / 120), atol=1e-6)
    assert np.allclose(measure_urdf(urdf, "spatial", 1), sqrt(10 / 16), atol=1e-6)
    arm = Arm.from_urdf(urdf)
    J = arm.jacobian(arm.q_ref)
    assert np.max(line_residuals(J, "PPPP" + "R" * 12)) < 1e-9
    assert np.linalg.matrix_rank(J[:3, :4]) == 3 and np.allclose(J[3:, :4], 0, atol=1e-12)


def test_no_design_and_bad_input():
    with pytest.raises(DesignError, match="optimize"):
        equal_ft_design(4)
    with pytest.raises(DesignError, match="optimize"):
        equal_ft_design(2, 4)
    with pytest.raises(DesignError, match="unknown kind"):
        equal_ft_design(3, kind="elbow")
    with pytest.raises(DesignError, match="m must"):
        equal_ft_design(0)
    with pytest.raises(DesignError, match="fewer joints"):
        equal_ft_design(3, 6, 4)
    with pytest.raises(DesignError, match="seed must be an integer >= 0; got -1"):
        equal_ft_design(3, kind="position", seed=-1)
    J = con.task_jacobian_from_null_space(con.pentagon_null_space())
    with pytest.raises(DesignError, match="fewer joints than task dimensions"):
        design_arm(J, "position", 4, name="x")  # r = 3: four failures leave 2 joints
    with pytest.raises(DesignError, match="number of failures f must be an integer >= 1"):
        design_arm(J, "position", 0, name="x")


@pytest.mark.parametrize("m", [1, 2, 4, 6])
def test_single_failure_designs_every_m(tmp_path, m):
    # f = 1: harmonic frames exist for every n > m; realised, emitted and measured
    d = equal_ft_design(m, f=1, restarts=10)
    assert d.realized and d.n == m + 1
    urdf, _ = d.write(tmp_path / "a.urdf")
    rho = measure_urdf(urdf, d.task, 1)
    assert np.allclose(rho, 1 / sqrt(m + 1), atol=1e-6)  # r = 1: every |n_i| = 1/sqrt(n)


def test_emitted_design_carries_task_and_nominal(tmp_path):
    from ftpin.arm import Arm

    d = equal_ft_design(5)
    urdf, _ = d.write(tmp_path / "a.urdf")
    arm = Arm.from_urdf(urdf)
    assert tuple(arm.default_task.split(",")) == d.task.rows or arm.default_task == d.task.name
    assert np.allclose(arm.q_ref, d.q_nominal, atol=1e-12)
    J = arm.jacobian(arm.q_ref, task=arm.default_task)
    assert np.allclose(relative_manipulabilities(J, 2), sqrt(10 / 45), atol=1e-6)


def test_planar_task_is_realised_by_a_spatial_arm(tmp_path):
    from ftpin.arm import Arm

    d = equal_ft_design(3, kind="planar")
    assert any("no planar nR arm" in note for note in d.notes)
    urdf, _ = d.write(tmp_path / "p.urdf")
    assert np.allclose(measure_urdf(urdf, "planar", 2), 1 / sqrt(5), atol=1e-6)
    arm = Arm.from_urdf(urdf)
    axes = arm.jacobian(arm.q_ref, task="orientation")
    assert not np.allclose(np.abs(axes[2]), 1.0)  # not all axes along z


def test_design_states_and_emits_the_tubes_of_its_links(tmp_path):
    steel = LinkTubes(density=7850.0, radius=0.02, wall=0.002, motor_mass=0.3)
    d = equal_ft_design(3, kind="position", tubes=steel)
    assert d.tubes == steel
    assert d.to_dict()["links"] == {
        "density": 7850.0,
        "radius": 0.02,
        "wall": 0.002,
        "motor_mass": 0.3,
    }
    assert "links: tubes of density 7850 kg/m^3, outer radius 0.02 m, wall 0.002 m" in str(d)
    urdf, _ = d.write(tmp_path / "steel.urdf")
    text = urdf.read_text()
    assert "density 7850 kg/m^3" in text
    # the emitted masses are those of the same table emitted with the same tubes directly
    ref = pin.buildModelFromXML(
        from_dh(d.table, density=7850.0, link_radius=0.02, wall=0.002, motor_mass=0.3)
    )
    got = pin.buildModelFromUrdf(str(urdf))
    assert [got.inertias[j].mass for j in range(1, 7)] == pytest.approx(
        [ref.inertias[j].mass for j in range(1, 7)], rel=1e-12
    )
    # write(tubes=...) overrides the design's own; default tubes are the aluminium default
    alu, _ = d.write(tmp_path / "alu.urdf", tubes=LinkTubes())
    assert "density 2700 kg/m^3" in alu.read_text()
    assert equal_ft_design(3, kind="position").to_dict()["links"]["density"] == 2700.0


def test_equal_ft_limits_refused_before_any_work():
    from ftpin.limits import LimitError

    with pytest.raises(LimitError, match="number of joints n is 100000 joints, over the limit"):
        equal_ft_design(3, 100_000, 1)
    with pytest.raises(LimitError, match="MAX_RESTARTS"):
        equal_ft_design(3, kind="position", restarts=10**9)
