"""Mass properties of a URDF (ftpin.io.urdf.dynamics): non-physical or unusable inertials are
dynamics problems; check_dynamics raises for the links and joints asked for."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers_urdf import INERTIA_1, chain3, doc, joint, line_of, link

import ftpin
from ftpin.errors import (
    DynamicsUnavailableError,
    UnknownFrameError,
    UnknownJointError,
    UrdfError,
)
from ftpin.io.urdf.check import check_urdf
from ftpin.io.urdf.dynamics import check_dynamics

# ------------------------------------------------------------------------------ dynamics


def rotated_inertia(moments: tuple[float, float, float]) -> str:
    """An inertia tensor R diag(moments) R^T for a fixed rotation R (closed form)."""
    rot = pin.rpy.rpyToMatrix(0.3, -0.7, 1.1)
    inertia = rot @ np.diag(moments) @ rot.T
    keys = {
        "ixx": (0, 0),
        "ixy": (0, 1),
        "ixz": (0, 2),
        "iyy": (1, 1),
        "iyz": (1, 2),
        "izz": (2, 2),
    }
    return (
        "<inertia "
        + " ".join(f'{k}="{float(inertia[i, j])!r}"' for k, (i, j) in keys.items())
        + "/>"
    )


@pytest.mark.parametrize(
    ("mass", "inertia", "fragment"),
    [
        (-2.0, INERTIA_1, "mass -2 is negative"),
        (0.0, INERTIA_1, "mass 0 with a non-zero inertia"),
        (1.0, rotated_inertia((-0.1, 1.0, 1.0)), "negative principal moment"),
        (1.0, rotated_inertia((1.0, 1.0, 3.0)), "triangle inequality"),
        (1e308, INERTIA_1, "mass 1e+308 kg is over the limit of 1e+06 kg"),
        (2e6, INERTIA_1, "(ftpin.limits.MAX_LINK_MASS;"),
        (1.0, rotated_inertia((1e307, 1e307, 1e307)), "(ftpin.limits.MAX_LINK_INERTIA;"),
        (1.0, rotated_inertia((2e6, 2e6, 3e6)), "kg m^2 is over the limit of 1e+06 kg m^2"),
    ],
)
def test_non_physical_inertials_are_dynamics_problems(
    mass: float, inertia: str, fragment: str
) -> None:
    text = doc(*chain3(l2=link("l2", mass, inertia)))
    info = check_urdf(text)  # kinematics still works: no error here
    line = line_of(text, '<link name="l2"')
    assert len(info.dynamics_problems) == 1
    problem = info.dynamics_problems[0]
    assert problem.startswith(f"link 'l2' (line {line}): ") and fragment in problem
    with pytest.raises(DynamicsUnavailableError, match="link 'l2'") as err:
        check_dynamics(info)
    assert fragment in str(err.value)
    with pytest.raises(DynamicsUnavailableError):
        check_dynamics(info, ["l1", "l2"])
    check_dynamics(info, ["base", "l1"])  # the bad link is not asked for


@pytest.mark.parametrize(
    "moments",
    [(1.0, 2.0, 2.5), (0.0, 1.0, 1.0), (0.0, 0.0, 0.0), (1.0, 1.0, 2.0)],
    ids=["generic", "thin rod", "point mass", "flat plate (equality)"],
)
def test_physical_inertials_pass(moments: tuple[float, float, float]) -> None:
    info = check_urdf(doc(*chain3(l2=link("l2", 1.5, rotated_inertia(moments)))))
    assert info.dynamics_problems == ()
    check_dynamics(info, joints=["j1", "j2"])
    # The tensor read back has the moments we built it from (eigenvalues, closed form).
    read = np.linalg.eigvalsh(np.array(info.links["l2"].inertia))
    np.testing.assert_allclose(read, sorted(moments), atol=1e-12)


def test_huge_mass_analyze_raises_ftpin_error_not_linalg_error() -> None:
    """A finite mass of 1e308 made the inertia matrix's SVD fail (LinAlgError); now the arm's
    dynamics are unavailable by name, and the kinematic indices still come out."""
    text = doc(*chain3(l2=link("l2", 1e308, INERTIA_1)))
    arm = ftpin.Arm.from_urdf(text, tip="l2")
    with pytest.warns(ftpin.FtpinWarning):
        report = ftpin.analyze(arm, task="vx,vy")
    assert np.isfinite(report.min_singular_value) and report.dynamics_unavailable
    with pytest.raises(DynamicsUnavailableError, match="MAX_LINK_MASS"):
        ftpin.analyze(arm, task="vx,vy", dynamics=True)


def test_massless_links_are_not_problems() -> None:
    zero = '<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>'
    info = check_urdf(
        doc(*chain3(), link("tool", 0.0, zero), joint("jt", "l2", "tool", "fixed", ""))
    )
    assert info.dynamics_problems == ()
    assert info.links["tool"].mass == 0.0 and info.links["base"].mass is None
    check_dynamics(info)


def test_joint_that_moves_no_mass() -> None:
    info = check_urdf(
        doc(
            link("base"),
            link("a"),
            link("b", 1.0),
            joint("j1", "base", "a"),
            joint("j2", "base", "b"),
        )
    )
    check_dynamics(info, joints=["j2"])
    with pytest.raises(DynamicsUnavailableError, match=r"joint 'j1' .*moves no mass"):
        check_dynamics(info, joints=["j1", "j2"])
    with pytest.raises(UnknownJointError, match="j9"):
        check_dynamics(info, joints=["j9"])
    with pytest.raises(UnknownFrameError, match="l9"):
        check_dynamics(info, ["l9"])


def test_check_dynamics_wrong_arguments() -> None:
    info = check_urdf(doc(*chain3()))
    for bad in (5, None, "robot"):
        with pytest.raises(
            UrdfError, match=f"expected the UrdfInfo of check_urdf, got {type(bad).__name__}"
        ):
            check_dynamics(bad)  # type: ignore[arg-type]
    with pytest.raises(UrdfError, match="links must be a list of names, not the string 'l1'"):
        check_dynamics(info, "l1")
    with pytest.raises(UrdfError, match="joints must be a list of names"):
        check_dynamics(info, joints="j1")
    check_dynamics(info, ["l1"], joints=["j1"])
