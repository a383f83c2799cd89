"""URDF/SRDF emission: Pinocchio reproduces the table's own numpy kinematics, every emitted
URDF passes ftpin's checks and loads in yourdfpy and Pinocchio, physical inertials, limits,
the nominal group_state, safe writing, ftpin.Arm, and the ``ftpin dh`` command."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy
from dh_tables import pin_jacobian, pin_model, random_lines, random_table

import ftpin.io.urdf.emit as emit
from ftpin.arm import Arm
from ftpin.design.synthesis import LineProjectionWarning, synthesize
from ftpin.dh import DHTable
from ftpin.errors import DesignError, FtpinError, OutputExistsError
from ftpin.indices import relative_manipulabilities
from ftpin.io.tables import read_table
from ftpin.io.urdf.check import check_urdf
from ftpin.io.urdf.dynamics import check_dynamics
from ftpin.io.urdf.emit import from_dh, matrix_to_rpy, srdf_from_dh, write


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize("seed_value", range(4))
def test_pinocchio_equals_numpy_at_random_configurations(convention: str, seed_value: int) -> None:
    rng = np.random.default_rng(100 + seed_value)
    t = random_table(rng, int(rng.integers(1, 9)), convention)
    model = pin_model(from_dh(t))
    assert model.nq == t.n
    for _ in range(5):
        q = rng.uniform(-math.pi, math.pi, t.n)
        np.testing.assert_allclose(pin_jacobian(model, q), t.jacobian(q), atol=1e-9)
        data = model.createData()
        pin.framesForwardKinematics(model, data, q)
        T = data.oMf[model.getFrameId("tool")].homogeneous
        np.testing.assert_allclose(T, t.forward_kinematics(q), atol=1e-9)


def test_every_emitted_urdf_passes_checks_and_loads(tmp_path: Path) -> None:
    rng = np.random.default_rng(4)
    tables = [random_table(rng, 7, c) for c in ("standard", "modified")]
    J, types = random_lines(rng, 7, prismatic=0.3)
    tables.append(synthesize(J, joint_types=types, allow_singular=True).table)
    tables.append(DHTable.standard(alpha=[0] * 3, a=[0] * 3, theta=[0] * 3, d=[0] * 3))  # a point
    for k, t in enumerate(tables):
        xml = from_dh(t)
        info = check_urdf(xml)
        assert info.dynamics_problems == ()
        check_dynamics(
            info, [f"link{i + 1}" for i in range(t.n)], joints=[f"joint{i + 1}" for i in range(t.n)]
        )
        path = tmp_path / f"arm{k}.urdf"
        path.write_text(xml)
        robot = yourdfpy.URDF.load(str(path))
        assert set(robot.link_map) == {"base_link", "tool", *(f"link{i + 1}" for i in range(t.n))}
        assert set(robot.joint_map) == {"tool_joint", *(f"joint{i + 1}" for i in range(t.n))}
        for i in range(t.n):
            link = robot.link_map[f"link{i + 1}"]
            axis = link.visuals[0]
            assert axis.geometry.cylinder is not None  # a cylinder along the joint axis
            np.testing.assert_allclose(axis.origin, np.eye(4), atol=1e-15)
        assert robot.link_map["tool"].visuals[0].geometry.sphere is not None
        model = pin_model(xml)
        assert model.existFrame("tool") and model.existFrame("base_link")
        assert [model.names[j] for j in range(1, model.njoints)] == [
            f"joint{i + 1}" for i in range(t.n)
        ]


def test_inertials_physical_and_from_density_closed_form() -> None:
    # one revolute link of length L, no offset: a joint cylinder (1.5 r, 4 r) plus a rod (r, L),
    # both solid (a wall as thick as the radius)
    L, r, rho = 0.8, 0.05, 2700.0
    t = DHTable.standard(alpha=[0.0], a=[L], theta=[0.0], d=[0.0])
    model = pin_model(from_dh(t, density=rho, link_radius=r, wall=r))
    inertia = model.inertias[1]
    m_joint = rho * math.pi * (1.5 * r) ** 2 * 4 * r
    m_rod = rho * math.pi * r * r * L
    assert math.isclose(inertia.mass, m_joint + m_rod, rel_tol=1e-12)
    assert math.isclose(inertia.lever[0], m_rod * L / 2 / (m_joint + m_rod), rel_tol=1e-12)
    # I_zz about the joint axis: cylinder m R^2/2 + rod (m (3 r^2 + L^2)/12 + m (L/2)^2)
    izz_axis = m_joint * (1.5 * r) ** 2 / 2 + m_rod * (3 * r * r + L * L) / 12 + m_rod * L**2 / 4
    com = inertia.lever
    izz_com = izz_axis - inertia.mass * (com[0] ** 2 + com[1] ** 2)
    assert math.isclose(inertia.inertia[2, 2], izz_com, rel_tol=1e-12)


def test_inertials_triangle_inequality_and_table_masses() -> None:
    rng = np.random.default_rng(9)
    t = random_table(rng, 6)
    masses = rng.uniform(0.5, 5.0, 6)
    tm = t.replace(mass=tuple(masses))
    for table in (t, tm):
        model = pin_model(from_dh(table))
        for j in range(1, model.njoints):
            ev = np.linalg.eigvalsh(model.inertias[j].inertia)
            assert ev[0] > 0 and ev[0] + ev[1] >= ev[2]
        H = pin.crba(model, model.createData(), table.q_nominal)
        assert np.linalg.eigvalsh(0.5 * (H + H.T))[0] > 0
    model = pin_model(from_dh(tm))
    np.testing.assert_allclose([model.inertias[j].mass for j in range(1, 7)], masses, rtol=1e-12)


def test_limits_and_nominal_group_state() -> None:
    t = DHTable.standard(
        alpha=[90, 0, 0],
        a=[0, 1, 0.5],
        theta=[10, 20, 0],
        d=[0.4, 0, 0.3],
        joint_types="RRP",
        lower=[-170, -90, -0.5],
        upper=[170, 120, 0.8],
        degrees=True,
    )
    model = pin_model(from_dh(t))
    np.testing.assert_allclose(
        model.lowerPositionLimit, [math.radians(-170), math.radians(-90), -0.5]
    )
    np.testing.assert_allclose(
        model.upperPositionLimit, [math.radians(170), math.radians(120), 0.8]
    )
    d = DHTable.standard(alpha=[0, 0], a=[1, 1], theta=[0, 0], d=[0, 0])
    md = pin_model(from_dh(d))
    np.testing.assert_allclose(md.upperPositionLimit, [math.pi, math.pi])
    # Pinocchio's own SRDF reader finds group_state "nominal" = q_nominal
    pin.loadReferenceConfigurationsFromXML(model, srdf_from_dh(t), False)
    np.testing.assert_allclose(model.referenceConfigurations["nominal"], t.q_nominal, atol=1e-15)


def test_design_frame_preserved_exactly(dissertation: dict) -> None:
    J = np.array(dissertation["jacobian_5_15"]["J"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LineProjectionWarning)
        s = synthesize(J)
        s_base = synthesize(J, origin="base")
    model = pin_model(from_dh(s.table))
    data = model.createData()
    pin.framesForwardKinematics(model, data, s.q_nominal)
    tool = data.oMf[model.getFrameId("tool")]
    np.testing.assert_allclose(tool.translation, 0, atol=1e-12)  # the tool point is the origin
    np.testing.assert_allclose(tool.rotation, np.eye(3), atol=1e-12)  # and world-aligned
    np.testing.assert_allclose(pin_jacobian(model, s.q_nominal), s.jacobian, atol=1e-12)
    # the base-at-origin variant: same orientation, so the same LOCAL_WORLD_ALIGNED Jacobian
    np.testing.assert_allclose(
        pin_jacobian(from_dh(s_base.table), s_base.q_nominal), s.jacobian, atol=1e-12
    )


def test_matrix_to_rpy_round_trip_incl_gimbal_lock() -> None:
    rng = np.random.default_rng(0)
    mats = [pin.rpy.rpyToMatrix(*rng.uniform(-3, 3, 3)) for _ in range(50)]
    for p in (math.pi / 2, -math.pi / 2, math.pi / 2 - 1e-9, -math.pi / 2 + 1e-7):
        mats.append(pin.rpy.rpyToMatrix(0.7, p, -1.2))
    for R in mats:
        rpy = matrix_to_rpy(R)
        np.testing.assert_allclose(pin.rpy.rpyToMatrix(*rpy), R, atol=2e-15)


def test_write_refuses_existing_and_is_atomic(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    t = DHTable.standard(alpha=[0, 0], a=[1, 1], theta=[0, 0.5], d=[0, 0])
    urdf, srdf = write(t, tmp_path / "arm.urdf")
    assert srdf == tmp_path / "arm.srdf"
    assert urdf.read_text() == from_dh(t) and srdf.read_text() == srdf_from_dh(t)
    with pytest.raises(OutputExistsError, match=r"arm\.urdf exists; pass force=True"):
        write(t, urdf)
    urdf.unlink()
    with pytest.raises(OutputExistsError, match=r"arm\.srdf exists"):  # checked before writing
        write(t, urdf)
    assert not urdf.exists()
    t2 = t.replace(theta=(0.0, 1.0))
    write(t2, urdf, force=True)
    assert "1.0" in srdf.read_text()

    def boom(*args: object, **kwargs: object) -> str:
        raise RuntimeError("disk full")

    monkeypatch.setattr(emit, "write_text_atomic", boom)
    with pytest.raises(RuntimeError):
        write(t, tmp_path / "other.urdf")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["arm.srdf", "arm.urdf"]
    with pytest.raises(FtpinError, match=r"folder .* does not exist"):
        write(t, tmp_path / "missing" / "x.urdf")


def test_arm_loads_design_with_nominal_reference(dissertation: dict, tmp_path: Path) -> None:
    J = np.array(dissertation["jacobian_5_11"]["J"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LineProjectionWarning)
        s = synthesize(J)
    path, _ = write(s.table, tmp_path / "design.urdf")
    arm = Arm.from_urdf(path)
    assert arm.tip == "tool" and arm.n == 6
    assert arm.joint_names == tuple(f"joint{i + 1}" for i in range(6))
    np.testing.assert_allclose(arm.q_ref, s.q_nominal, atol=1e-15)
    Ja = arm.jacobian(arm.q_ref)
    np.testing.assert_allclose(Ja, s.jacobian, atol=1e-9)
    Jo = arm.jacobian(arm.q_ref, task="orientation")
    for f in (1, 2, 3):
        np.testing.assert_allclose(
            relative_manipulabilities(Jo, f),
            relative_manipulabilities(s.jacobian[3:], f),
            atol=1e-9,
        )
    assert arm.has_dynamics
    assert np.linalg.eigvalsh(arm.inertia(arm.q_ref))[0] > 0


def test_template_folder(tmp_path: Path) -> None:
    folder = emit.templates_dir()
    assert all(folder.joinpath(f).is_file() for f in emit.TEMPLATE_FILES)
    with pytest.raises(FtpinError, match=r"lacks robot\.urdf"):
        from_dh(DHTable.standard(alpha=[0], a=[1], theta=[0], d=[0]), templates=tmp_path)


def test_from_dh_bad_arguments() -> None:
    t = DHTable.standard(alpha=[0], a=[1], theta=[0], d=[0])
    with pytest.raises(DesignError, match="density must be a positive"):
        from_dh(t, density=0)
    with pytest.raises(DesignError, match="link_radius must be a positive"):
        from_dh(t, link_radius=-1)
    with pytest.raises(DesignError, match="density must be a positive finite number, got '1'"):
        from_dh(t, density="1")  # type: ignore[arg-type]
    with pytest.raises(DesignError, match="link_radius must be a positive"):
        from_dh(t, link_radius="thin")  # type: ignore[arg-type]
    with pytest.raises(DesignError, match="needs a DHTable"):
        from_dh("alpha,a,theta,d")  # type: ignore[arg-type]
    with pytest.raises(DesignError, match="robot name"):
        from_dh(t, name='x"y')
    with pytest.raises(DesignError, match="robot name"):  # the SRDF's name attribute too
        srdf_from_dh(t, name="a<b")


def test_write_documents_writes_the_given_text(tmp_path: Path) -> None:
    t = DHTable.standard(alpha=[0, 0], a=[1, 1], theta=[0, 0.5], d=[0, 0])
    urdf_xml, srdf_xml = from_dh(t), srdf_from_dh(t, task="planar")
    urdf, srdf = emit.write_documents(tmp_path / "arm.urdf", urdf_xml, srdf_xml)
    assert srdf == tmp_path / "arm.srdf"
    assert urdf.read_text() == urdf_xml and srdf.read_text() == srdf_xml
    with pytest.raises(OutputExistsError, match=r"arm\.urdf exists"):
        emit.write_documents(urdf, urdf_xml)
    assert emit.write_documents(tmp_path / "only.urdf", urdf_xml) == (tmp_path / "only.urdf", None)
    assert not (tmp_path / "only.srdf").exists()
    with pytest.raises(FtpinError, match=r"must not end in \.srdf"):
        emit.write_documents(tmp_path / "x.srdf", urdf_xml, srdf_xml)


def test_cli_dh_emits_the_table_once(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import ftpin.cli.common as cli_common
    from ftpin.cli.main import main

    csv = tmp_path / "t.csv"
    csv.write_text("alpha,a,theta,d\n90,0,0,0\n0,1,30,0\n")
    calls: list[str] = []

    def counted(table: DHTable, **kwargs: object) -> str:
        calls.append(table.name)
        return from_dh(table, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(cli_common, "from_dh", counted)
    monkeypatch.setattr(emit, "from_dh", counted)
    assert main(["dh", str(csv), "-o", str(tmp_path / "t.urdf"), "--json"]) == 0
    assert len(calls) == 1
    assert (tmp_path / "t.urdf").read_text() == from_dh(read_table(csv))


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "ftpin", *args], capture_output=True, text=True, check=False
    )


def test_cli_dh(dissertation: dict, tmp_path: Path) -> None:
    rows = dissertation["table_5_3"]["rows"]
    csv = tmp_path / "t53.csv"
    csv.write_text("alpha,a,theta,d\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n")
    out = tmp_path / "t53.urdf"
    r = _cli("dh", str(csv), "-o", str(out), "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["convention"] == "standard" and doc["task"] == "spatial"
    np.testing.assert_allclose(
        np.degrees([x["alpha"] for x in doc["rows"]]), np.array(rows)[:, 0], atol=1e-12
    )
    np.testing.assert_allclose(np.degrees(doc["q_nominal"]), np.array(rows)[:, 2], atol=1e-12)
    assert out.exists() and out.with_suffix(".srdf").exists()
    r = _cli("dh", str(csv), "-o", str(out))
    assert r.returncode == 2 and "exists" in r.stderr and "Traceback" not in r.stderr
    r = _cli("dh", str(csv), "-o", str(out), "--force")
    assert r.returncode == 0 and "standard DH" in r.stdout and "wrote" in r.stdout
    bad = tmp_path / "bad.csv"
    bad.write_text("alpha,a,theta,d,type\n0,1,0,0,R\n0,-1,0,0,R\n")
    r = _cli("dh", str(bad), "-o", str(tmp_path / "bad.urdf"))
    assert r.returncode == 2 and "a = -1.0 < 0" in r.stderr
    assert not (tmp_path / "bad.urdf").exists()
    r = _cli("dh", str(bad), "--normalize-lengths")
    assert r.returncode == 0 and "nothing written" in r.stdout


def test_published_ur5_dh_matches_example_robot_data_urdf() -> None:
    """Universal Robots' published standard DH of the UR5 (negative a, normalised) against
    the independent UR5 URDF of example-robot-data: same Jacobian at random configurations
    up to one fixed rotation of the base (UR's base_link is turned 180 deg about z)."""
    ur5 = DHTable.standard(
        alpha=[math.pi / 2, 0, 0, math.pi / 2, -math.pi / 2, 0],
        a=[0, -0.425, -0.39225, 0, 0, 0],
        theta=[0] * 6,
        d=[0.089159, 0, 0, 0.10915, 0.09465, 0.0823],
        normalize_lengths=True,
    )
    arm = Arm.from_example("ur5")
    model = pin_model(from_dh(ur5))
    rng = np.random.default_rng(12)
    Rz180 = np.diag([-1.0, -1.0, 1.0])
    for q in rng.uniform(-math.pi, math.pi, (5, 6)):
        Ja = arm.jacobian(q)
        for J in (ur5.jacobian(q), pin_jacobian(model, q)):
            np.testing.assert_allclose(Rz180 @ J[:3], Ja[:3], atol=1e-9)
            np.testing.assert_allclose(Rz180 @ J[3:], Ja[3:], atol=1e-9)


def test_cli_dh_refuses_a_table_over_the_row_limit(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    from ftpin.cli.main import main
    from ftpin.limits import MAX_URDF_JOINTS

    csv = tmp_path / "long.csv"
    csv.write_text("alpha,a,theta,d\n" + "0,0.1,0,0\n" * 5000)
    out = tmp_path / "long.urdf"
    assert main(["dh", str(csv), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert (
        len(err) == 1
        and f"5000, over the limit of {MAX_URDF_JOINTS}" in err[0]
        and "MAX_URDF_JOINTS" in err[0]
    )
    assert not out.exists() and not out.with_suffix(".srdf").exists()


@pytest.mark.parametrize(
    ("table", "kwargs"),
    [
        (DHTable.standard(alpha=[0, 0], a=[1e300, 1], theta=[0, 0], d=[0, 0]), {}),
        (DHTable.standard(alpha=[0], a=[1], theta=[0], d=[1e200], joint_types="P"), {}),
        (DHTable.standard(alpha=[0, 0], a=[1, 1], theta=[0, 0], d=[0, 0]), {"link_radius": 1e200}),
    ],
)
def test_from_dh_refuses_an_arm_whose_inertia_overflows(table: DHTable, kwargs: dict) -> None:
    # a link of 1e300 m (or a rod of radius 1e200 m) has a mass of over 1.8e308 kg: float64
    # overflows (it used to escape as numpy's LinAlgError or Python's OverflowError)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # and no numpy overflow warnings on the way
        with pytest.raises(DesignError, match=r"overflows float64.*too large"):
            from_dh(table, **kwargs)


def test_cli_dh_with_an_overflowing_length_is_one_error_line(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    from ftpin.cli.main import main

    csv = tmp_path / "huge.csv"
    csv.write_text("alpha,a,theta,d\n0,1e300,0,0\n0,1,0,0\n")
    assert main(["dh", str(csv), "-o", str(tmp_path / "huge.urdf")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("ftpin: error: base_link:"), err
    assert not (tmp_path / "huge.urdf").exists()
