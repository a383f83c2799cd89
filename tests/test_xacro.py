"""Reading .urdf.xacro files (ftpin.io.xacro): the expansion against the same arm written
out by hand, and the untrusted-input refusals (files outside the package dirs, the
environment, Python's eval, unbounded expansions), each one line naming the file."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import ftpin
from ftpin.errors import UrdfError
from ftpin.io.xacro import read_xacro
from ftpin.limits import LimitError
from tests.cli_helpers import run

XACRO = '<robot name="{name}" xmlns:xacro="http://www.ros.org/wiki/xacro">{body}</robot>'
ARM = """
  <xacro:arg name="prefix" default=""/>
  <xacro:property name="L" value="0.5"/>
  <xacro:property name="lim" value="${xacro.load_yaml('$(find my_pkg)/config/limits.yaml')}"/>
  <xacro:include filename="$(find my_pkg)/urdf/rod.xacro"/>
  <link name="$(arg prefix)base"/>
  <xacro:rod name="$(arg prefix)l1" length="${L}" mass="2"/>
  <xacro:rod name="$(arg prefix)l2" length="${L * 0.8}" mass="${1 + 0.5}"/>
  <joint name="$(arg prefix)shoulder" type="revolute">
    <parent link="$(arg prefix)base"/><child link="$(arg prefix)l1"/><axis xyz="0 0 1"/>
    <limit lower="${-pi}" upper="${pi}" effort="10" velocity="1"/></joint>
  <joint name="$(arg prefix)elbow" type="revolute">
    <parent link="$(arg prefix)l1"/><child link="$(arg prefix)l2"/>
    <origin xyz="${L} 0 0" rpy="0 0 ${radians(10)}"/><axis xyz="0 0 1"/>
    <limit lower="${lim['elbow']['lower']}" upper="${lim.elbow.upper}" effort="10" velocity="1"/>
  </joint>
  <link name="$(arg prefix)tool"/>
  <joint name="$(arg prefix)tool_joint" type="fixed"><parent link="$(arg prefix)l2"/>
    <child link="$(arg prefix)tool"/><origin xyz="${L * 0.8} 0 0"/></joint>
"""
ROD = """<xacro:macro name="rod" params="name length mass">
  <link name="${name}"><inertial><origin xyz="${length / 2} 0 0"/><mass value="${mass}"/>
    <inertia ixx="1e-9" iyy="${mass * length**2 / 12}" izz="${mass * length**2 / 12}"
             ixy="0" ixz="0" iyz="0"/></inertial></link>
</xacro:macro>"""


def _hand_written(prefix: str = "") -> str:
    """The URDF the xacro file stands for, expanded by hand."""
    p = prefix

    def rod(name: str, length: float, mass: float) -> str:
        i = mass * length**2 / 12
        return (
            f'<link name="{name}"><inertial><origin xyz="{length / 2} 0 0"/><mass value="{mass}"/>'
            f'<inertia ixx="1e-9" iyy="{i}" izz="{i}" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        )

    lim = math.radians(150)
    return (
        f'<robot name="xarm"><link name="{p}base"/>{rod(p + "l1", 0.5, 2)}{rod(p + "l2", 0.4, 1.5)}'
        f'<joint name="{p}shoulder" type="revolute"><parent link="{p}base"/><child link="{p}l1"/>'
        f'<axis xyz="0 0 1"/><limit lower="{-math.pi}" upper="{math.pi}" effort="10" velocity="1"/>'
        f'</joint><joint name="{p}elbow" type="revolute"><parent link="{p}l1"/>'
        f'<child link="{p}l2"/>'
        f'<origin xyz="0.5 0 0" rpy="0 0 {math.radians(10)}"/><axis xyz="0 0 1"/>'
        f'<limit lower="{-lim}" upper="{lim}" effort="10" velocity="1"/></joint>'
        f'<link name="{p}tool"/><joint name="{p}tool_joint" type="fixed"><parent link="{p}l2"/>'
        f'<child link="{p}tool"/><origin xyz="0.4 0 0"/></joint></robot>'
    )


@pytest.fixture
def package(tmp_path: Path) -> Path:
    """A ROS workspace ``ws/my_pkg`` with the arm's xacro, an include and a YAML file."""
    pkg = tmp_path / "ws" / "my_pkg"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "config").mkdir()
    (pkg / "package.xml").write_text("<package/>")
    (pkg / "config" / "limits.yaml").write_text(
        "elbow:\n  lower: !degrees -150\n  upper: !degrees 150\n"
    )
    (pkg / "urdf" / "rod.xacro").write_text(XACRO.format(name="rod", body=ROD))
    (pkg / "urdf" / "arm.urdf.xacro").write_text(XACRO.format(name="xarm", body=ARM))
    return pkg


def _evil(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "evil.urdf.xacro"
    path.write_text(XACRO.format(name="r", body=body + '<link name="base"/>'))
    return path


def test_the_expansion_is_the_arm_written_by_hand(package: Path) -> None:
    arm = ftpin.Arm.from_urdf(package / "urdf" / "arm.urdf.xacro")
    ref = ftpin.Arm.from_urdf(_hand_written())
    assert arm.joint_names == ref.joint_names == ("shoulder", "elbow")
    np.testing.assert_allclose(arm.upper, [math.pi, math.radians(150)], rtol=1e-15)
    q = np.array([0.4, -1.1])
    np.testing.assert_allclose(arm.jacobian(q), ref.jacobian(q), atol=1e-15)
    np.testing.assert_allclose(arm.inertia(q), ref.inertia(q), atol=1e-15)
    left = ftpin.Arm.from_urdf(package / "urdf" / "arm.urdf.xacro", xacro_args={"prefix": "l_"})
    assert left.joint_names == ("l_shoulder", "l_elbow") and left.tip == "l_tool"


def test_find_resolves_in_the_package_dirs_only(package: Path, tmp_path: Path) -> None:
    # a copy outside the workspace finds my_pkg only when told where it is
    other = tmp_path / "elsewhere"
    other.mkdir()
    copy = other / "arm.urdf.xacro"
    copy.write_text((package / "urdf" / "arm.urdf.xacro").read_text())
    with pytest.raises(UrdfError, match=r"\$\(find my_pkg\): no package 'my_pkg'.*--package-dir"):
        ftpin.Arm.from_urdf(copy)
    arm = ftpin.Arm.from_urdf(copy, package_dirs=[package.parent])
    assert arm.n == 2


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ('<xacro:include filename="/etc/hostname"/>', r"/etc/hostname is outside the folders"),
        ("<link name=\"${xacro.load_yaml('/etc/passwd')}\"/>", "/etc/passwd is outside"),
        ('<link name="$(env HOME)"/>', r"\$\(env HOME\): ftpin does not read environment"),
        ('<link name="$(eval __import__)"/>', "name '__import__' is not allowed"),
        ('<link name="$(eval open)"/>', "name 'open' is not defined"),
        (
            "<link name=\"${vars(python.type)['__subclasses__']}\"/>",
            "passing 'type' as an argument is not allowed",
        ),
        (
            '<link name="${python.vars}"/><link name="${().__class__}"/>',
            "__class__' is not allowed",
        ),
        ("<link name=\"${'a' * 10**9}\"/>", "MAX_XACRO_VALUE_SIZE"),
        ('<link name="${str(10**10**8)}"/>', "MAX_XACRO_VALUE_SIZE"),
        ('<link name="${factorial(10**6)}"/>', "calling 'factorial' is not allowed"),
        ('<link name="$(arg missing)"/>', "Undefined substitution argument missing"),
        ('<xacro:macro name="m" params=""><xacro:m/></xacro:macro><xacro:m/>', "nested too deeply"),
    ],
)
def test_what_xacro_may_not_do(tmp_path: Path, body: str, message: str) -> None:
    with pytest.raises(UrdfError, match=message) as info:
        read_xacro(_evil(tmp_path, body))
    assert "evil.urdf.xacro" in str(info.value) and "\n" not in str(info.value)


def test_expansions_are_bounded(tmp_path: Path) -> None:
    levels = "".join(
        f'<xacro:macro name="m{i}" params=""><xacro:m{i - 1}/><xacro:m{i - 1}/></xacro:macro>'
        for i in range(1, 16)
    )
    bomb = _evil(tmp_path, f'<xacro:macro name="m0" params=""/>{levels}<xacro:m15/>')
    with pytest.raises(LimitError, match="MAX_XACRO_MACRO_CALLS"):
        read_xacro(bomb)
    loop = tmp_path / "loop.urdf.xacro"
    loop.write_text(XACRO.format(name="r", body='<xacro:include filename="loop.urdf.xacro"/>'))
    with pytest.raises(LimitError, match="MAX_XACRO_INCLUDE_DEPTH"):
        read_xacro(loop)
    dtd = tmp_path / "dtd.urdf.xacro"
    dtd.write_text('<!DOCTYPE r [<!ENTITY a "b">]>' + XACRO.format(name="r", body=""))
    with pytest.raises(UrdfError, match="DOCTYPE declaration found"):
        read_xacro(dtd)


def test_optenv_gives_its_default_and_never_reads_the_environment(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("FTPIN_SECRET", "leaked")
    text = read_xacro(_evil(tmp_path, '<link name="x$(optenv FTPIN_SECRET safe)"/>'))
    assert "xsafe" in text and "leaked" not in text


def test_cli_reads_xacro_with_args(capsys, package: Path) -> None:
    path = package / "urdf" / "arm.urdf.xacro"
    code, out, err = run(capsys, "analyze", path, "--xacro-arg", "prefix=r_", "--task", "vx,vy")
    assert code == 0, err
    assert "r_shoulder" in out and "tool frame r_tool" in out
    code, _, err = run(capsys, "analyze", path, "--xacro-arg", "prefix")
    assert code == 2 and "give NAME=VALUE" in err
    code, _, err = run(capsys, "analyze", "panda", "--xacro-arg", "a=b")
    assert code == 2 and "named arm" in err
