"""ftpin's exact planar method against the independent pixel evaluation of the tests
(tests/_planar_exact.py, a scan of θ1 with the 2R's inverse kinematics; ftpin scans θ2)."""

from __future__ import annotations

import math

import pytest

import ftpin
from ftpin.workspace import failure_tolerant_workspace
from tests._planar_exact import ftw_pixels

SETS = {
    "literature optimum": ((-18.2074, 18.2074), (-111.3415, 111.3415), (-111.3415, 111.3415)),
    "docs §7.3": ((-21.9, 21.9), (-103.0, 77.4), (-105.0, -66.4)),
    "README": ((-90.0, 90.0), (20.0, 100.0), (20.0, 100.0)),
}


@pytest.mark.parametrize("name", sorted(SETS))
def test_exact_method_has_the_cells_of_an_independent_evaluation(name: str) -> None:
    """W and the FTW at 4 cm: the same cell counts as the independent evaluation, pixel for
    pixel (they were 0.14 % apart on the optimum's FTW at 1 cm before the margins between
    scanned elbow angles were interpolated)."""
    arm = ftpin.Arm.from_example("planar3r")
    lim = [(math.radians(a), math.radians(b)) for a, b in SETS[name]]
    h = 0.04
    w, ftw, pixels = ftw_pixels((1.0, 1.0, 1.0), lim, h, whole_w=True)
    r = failure_tolerant_workspace(
        arm, dict(zip(arm.joint_names, lim, strict=True)), resolution=h, progress=False
    )
    assert r.method == "exact"
    assert r.w_measure == pytest.approx(w, abs=2 * h * h)  # at most two cells apart
    assert r.ftw_measure == pytest.approx(ftw, abs=2 * h * h)
    assert pixels.shape[0] == round(ftw / (h * h))


def test_the_literature_optimum_is_worth_3_561() -> None:
    """±18.2074°, ±111.3415°, ±111.3415°: 3.562 m^2 by the polar quadrature, 3.5618 m^2 by
    the independent evaluation at 1 cm (the figure 3.561 of the literature's code)."""
    arm = ftpin.Arm.from_example("planar3r")
    lim = [(math.radians(a), math.radians(b)) for a, b in SETS["literature optimum"]]
    _, ftw, _ = ftw_pixels((1.0, 1.0, 1.0), lim, 0.01)
    assert 3.559 < ftw < 3.564
    from ftpin.workspace import Planar3R, artificial_limits, physical_limits
    from ftpin.workspace.optimum import quadrature

    planar = Planar3R.from_arm(arm, (0, 1), physical_limits(arm))
    art = artificial_limits(arm, dict(zip(arm.joint_names, lim, strict=True)))
    assert planar.ftw_area(art, *quadrature(3.0, 0.01)) == pytest.approx(ftw, abs=1e-3)
