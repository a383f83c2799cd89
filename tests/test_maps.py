"""Configuration maps, checked against the planar 3R's closed forms (dissertation sec. 6.4).

Independent sources: the closed-form Jacobian (6.10) and null vector (6.12), whose
components are the reduced manipulabilities and whose norm is w; the dissertation's (6.19) and
(6.20); the figures in tests/data/dissertation_figures.json (planar3r); ftpin.analyze at the same
configurations; and the fact that theta1 plays no role (sec. 6.4.1).
"""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest

import ftpin
from ftpin.analysis.maps import MAP_INDICES, configuration_map, parse_map_index
from ftpin.arm import Arm, FtpinWarning
from ftpin.errors import (
    ConfigurationError,
    DynamicsUnavailableError,
    FtpinError,
    OutputExistsError,
    UnknownJointError,
)
from ftpin.robots import planar_3r_urdf


@pytest.fixture(scope="module")
def r3() -> Arm:
    return Arm.from_urdf(planar_3r_urdf(), tip="tool")


def closed_form(t2: np.ndarray, t3: np.ndarray, t1: float = 0.0) -> dict[str, np.ndarray]:
    s2, s3, s23 = np.sin(t2), np.sin(t3), np.sin(t2 + t3)
    c2, c3, c23 = np.cos(t2), np.cos(t3), np.cos(t2 + t3)
    nJ = np.stack([s3, -s3 - s23, s2 + s23], axis=-1)  # (6.12), unit links
    w = np.linalg.norm(nJ, axis=-1)
    den = 112 / 9 - 9 * c2**2 - 7 * c3**2 - 4 * c23**2 + 9 * c2 * c3 * c23
    a1, a12, a123 = t1, t1 + t2, t1 + t2 + t3
    J = np.stack(
        [  # (6.10)
            np.stack(
                [
                    -np.sin(a1) - np.sin(a12) - np.sin(a123),
                    -np.sin(a12) - np.sin(a123),
                    -np.sin(a123),
                ],
                axis=-1,
            ),
            np.stack(
                [np.cos(a1) + np.cos(a12) + np.cos(a123), np.cos(a12) + np.cos(a123), np.cos(a123)],
                axis=-1,
            ),
        ],
        axis=-2,
    )
    return {
        "nJ": nJ,
        "w": w,
        "J": J,
        "du3": np.abs(s2) / (50 * den),
        "dl3_published": np.abs(s2 + s23) / (25 * den),
    }


GRID = 13  # every 30 degrees from -180 to 180


def test_kinematic_maps_match_closed_forms(r3):
    x = np.linspace(-np.pi, np.pi, GRID)
    T2, T3 = np.meshgrid(x, x)
    cf = closed_form(T2, T3)
    nJ, w = cf["nJ"], cf["w"]
    singular = w < 1e-9
    assert singular.sum() >= 4  # (0, 0), (+-180, +-180) ... are singular
    ok = ~singular

    def grid(index: str) -> np.ndarray:
        m = configuration_map(r3, index, ["joint2", "joint3"], grid=GRID, task="vx,vy")
        np.testing.assert_allclose(m.x, x)
        np.testing.assert_allclose(m.y, x)
        return m.values

    np.testing.assert_allclose(grid("manipulability"), w, atol=1e-12)
    rho = np.abs(nJ) / np.where(ok, w, 1.0)[..., None]
    mr = grid("min_relative")
    assert np.isnan(mr[singular]).all()  # undefined, never a number made of round-off
    np.testing.assert_allclose(mr[ok], rho.min(axis=-1)[ok], atol=1e-10)
    np.testing.assert_allclose(grid("worst_relative:1")[ok], rho.min(axis=-1)[ok], atol=1e-10)
    np.testing.assert_allclose(grid("relative:joint2")[ok], rho[..., 1][ok], atol=1e-10)
    np.testing.assert_allclose(
        grid("min_reduced")[ok], np.abs(nJ).min(axis=-1)[ok], atol=1e-10
    )  # Figure 6.3
    sv = np.linalg.svd(cf["J"], compute_uv=False)
    cond = grid("condition_number")
    with np.errstate(divide="ignore"):
        cf_cond = sv[..., 0] / sv[..., 1]
    np.testing.assert_allclose(cond[ok], cf_cond[ok], rtol=1e-9)
    assert np.isinf(cond[singular]).all()
    np.testing.assert_allclose(grid("min_singular_value")[ok], sv[..., 1][ok], rtol=1e-9)
    # f = 2 > r = 1: every two-joint failure is fault intolerant
    assert (grid("worst_relative:2")[ok] == 0).all()


def test_dynamic_maps_match_6_19_and_6_20(r3):
    x = np.linspace(-np.pi, np.pi, GRID)
    T2, T3 = np.meshgrid(x, x)
    cf = closed_form(T2, T3)
    ok = cf["w"] > 1e-9
    du = configuration_map(
        r3, "dynamic_free:joint3", ["joint2", "joint3"], grid=GRID, task="vx,vy"
    ).values
    np.testing.assert_allclose(du[ok], cf["du3"][ok], rtol=1e-9, atol=1e-15)  # Figure 6.6
    dp = configuration_map(
        r3, "dynamic_locked_published:joint3", ["joint2", "joint3"], grid=GRID, task="vx,vy"
    ).values
    np.testing.assert_allclose(dp[ok], cf["dl3_published"][ok], rtol=1e-9, atol=1e-15)


def test_maps_agree_with_analyze_at_grid_points(r3, dissertation):
    fig = dissertation["planar3r"]
    m = configuration_map(
        r3,
        "relative:joint3",
        ["joint2", "joint3"],
        grid=(7, 5),
        x_range=(np.radians(-90), np.radians(90)),
        y_range=(np.radians(-120), np.radians(120)),
        task="vx,vy",
    )
    dl = configuration_map(
        r3,
        "dynamic_locked:joint3",
        ["joint2", "joint3"],
        grid=(7, 5),
        x_range=(np.radians(-90), np.radians(90)),
        y_range=(np.radians(-120), np.radians(120)),
        task="vx,vy",
    )
    assert m.values.shape == (5, 7)
    for i in range(5):
        for j in range(7):
            q = np.array([0.0, m.x[j], m.y[i]])
            rep = ftpin.analyze(r3, q, task="vx,vy", failures=1)
            fr = rep.failure(locked=["joint3"])
            if rep.singular:  # (0, 0): rho undefined in both
                assert np.isnan(m.values[i, j]) and np.isnan(fr.relative_manipulability)
                continue
            assert m.values[i, j] == pytest.approx(fr.relative_manipulability, abs=1e-10)
            assert dl.values[i, j] == pytest.approx(fr.dynamic_locked, rel=1e-9, abs=1e-15)
    # Figure 6.2 / (6.15): (0, 30, -60) is fault intolerant to joint 3 locked
    q6 = np.radians(fig["config_6_13_deg"])
    at = configuration_map(
        r3,
        "relative:joint3",
        ["joint2", "joint3"],
        grid=3,
        x_range=(q6[1] - 0.1, q6[1] + 0.1),
        y_range=(q6[2] - 0.1, q6[2] + 0.1),
        task="vx,vy",
    )
    assert at.value_at(q6[1], q6[2]) == 0.0
    nJ = np.array(fig["nJ_6_15"])
    assert at.values[0, 0] > 0 and nJ[2] == 0


def test_any_two_joints_theta1_plays_no_role(r3):
    m = configuration_map(
        r3, "min_relative", ["joint1", "joint3"], grid=9, task="vx,vy", q=np.radians([0, 40, 0])
    )
    np.testing.assert_allclose(m.values, m.values[:, :1].repeat(9, axis=1), atol=1e-12)
    assert m.joints == ("joint1", "joint3") and m.columns == (0, 2)


def test_panda_map_against_analyze():
    panda = Arm.from_example("panda")
    m = configuration_map(
        panda, "relative_dynamic_free:panda_joint2", ["panda_joint4", "panda_joint2"], grid=4
    )
    q = panda.q_ref.copy()
    q[3], q[1] = m.x[2], m.y[1]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FtpinWarning)
        fr = ftpin.analyze(panda, q, failures=1).failure(free=["panda_joint2"])
    assert m.values[1, 2] == pytest.approx(fr.relative_dynamic, rel=1e-8)


def test_plots_leave_the_backend_and_pyplot_alone(r3, tmp_path):
    """Plotting a map (or a histogram) must not switch the caller's matplotlib backend (a
    notebook's inline one) nor leave figures open in pyplot."""
    import matplotlib
    import matplotlib.pyplot as plt

    from ftpin.analysis import plot_histogram, sample_statistics

    m = configuration_map(r3, "manipulability", ["joint2", "joint3"], grid=5, progress=False)
    st = sample_statistics(r3, 20, seed=1, task="vx,vy", failures=1, progress=False)
    before = matplotlib.get_backend()
    plt.switch_backend("svg")  # stands for any backend other than Agg
    try:
        figs = plt.get_fignums()
        fig = m.figure()
        m.plot(tmp_path / "m.png")
        m.plot(tmp_path / "s.svg", surface=True)
        plot_histogram(st, "manipulability", tmp_path / "h.png")
        assert matplotlib.get_backend() == "svg"
        assert plt.get_fignums() == figs
        assert fig.axes and fig.axes[0].get_xlabel() == "joint2 [deg]"
    finally:
        plt.switch_backend(before)


def test_outputs(r3, tmp_path):
    m = configuration_map(r3, "condition_number", ["joint2", "joint3"], grid=15, task="vx,vy")
    npz = tmp_path / "m.npz"
    m.save_npz(npz)
    with np.load(npz) as z:
        np.testing.assert_array_equal(z["values"], m.values)
        assert list(z["joints"]) == ["joint2", "joint3"] and str(z["index"]) == "condition_number"
    with pytest.raises(OutputExistsError):
        m.save_npz(npz)
    png, svg = tmp_path / "m.png", tmp_path / "m.svg"
    m.plot(png)
    m.plot(svg, surface=True)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in svg.read_bytes()[:500]
    with pytest.raises(OutputExistsError):
        m.plot(png)
    with pytest.raises(FtpinError, match=r"\.png or \.svg"):
        m.plot(tmp_path / "m.jpg")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.npz", "m.png", "m.svg"]


def test_bad_input(r3):
    with pytest.raises(FtpinError, match="at least 2"):
        configuration_map(r3, "manipulability", ["joint2", "joint3"], grid=1)
    with pytest.raises(FtpinError, match=r"would take about .* s"):
        configuration_map(r3, "manipulability", ["joint2", "joint3"], grid=5000)
    with pytest.raises(FtpinError, match="valid indices: manipulability"):
        configuration_map(r3, "manipulabilty", ["joint2", "joint3"])
    with pytest.raises(UnknownJointError, match="joint1, joint2, joint3"):
        configuration_map(r3, "manipulability", ["joint2", "elbow"])
    with pytest.raises(UnknownJointError, match="not an actuated joint"):
        configuration_map(r3, "manipulability", ["joint2", "tool_joint"])
    with pytest.raises(UnknownJointError):
        parse_map_index("dynamic_free:joint9", r3)
    with pytest.raises(FtpinError, match="needs the failed joint"):
        parse_map_index("relative", r3)
    with pytest.raises(FtpinError, match=r"1\.\.2"):
        parse_map_index("min_relative:3", r3)
    with pytest.raises(FtpinError, match="two joints"):
        configuration_map(r3, "manipulability", ["joint2"])
    with pytest.raises(FtpinError, match="low < high"):
        configuration_map(r3, "manipulability", ["joint2", "joint3"], x_range=(1.0, 0.0))
    with pytest.raises(ConfigurationError, match=r"shape \(3,\); got shape \(2, 3\)"):
        configuration_map(r3, "manipulability", ["joint2", "joint3"], q=np.zeros((2, 3)))
    for chunk in (0, -3, 2.5, True):
        with pytest.raises(ConfigurationError, match="chunk must be a positive integer"):
            configuration_map(r3, "manipulability", ["joint2", "joint3"], grid=3, chunk=chunk)
    massless = planar_3r_urdf(mass=0.0)
    arm = Arm.from_urdf(massless, tip="tool")
    with pytest.raises(DynamicsUnavailableError):
        configuration_map(arm, "dynamic_free:joint3", ["joint2", "joint3"], grid=3)
    assert "dynamic_free:JOINT[+...]" in MAP_INDICES


# ------------------------------------------------------------------ maps without variation
def _texts(fig) -> str:
    return " ".join(t.get_text() for ax in fig.axes for t in ax.texts)


def test_identically_zero_map_says_so(tmp_path):
    """Panda, spatial task, min_relative over joints 2 and 4 at the reference: 0 everywhere.
    Second method: ftpin.analyze at grid points (worst single failure 0, not singular)."""
    panda = ftpin.Arm.from_example("panda")
    m = configuration_map(
        panda, "min_relative", ["panda_joint2", "panda_joint4"], grid=7, progress=False
    )
    for i, j in ((0, 0), (3, 5), (6, 6)):
        q = m.q_fixed.copy()
        q[m.columns[0]], q[m.columns[1]] = m.x[j], m.y[i]
        rep = ftpin.analyze(panda, q, failures=1)
        assert not rep.singular and rep.worst_case[1].relative_manipulability == 0.0
    assert m.degenerate is not None and "identically 0" in m.degenerate
    for surface in (False, True):
        fig = m.figure(surface=surface)
        assert "identically 0" in _texts(fig)
        bars = [ax for ax in fig.axes if ax.get_ylabel() == f"{m.label} [1]"]
        assert len(bars) == 1, "a colorbar labelled with the index"
    m.save_npz(tmp_path / "m.npz")
    with np.load(tmp_path / "m.npz") as z:
        assert "identically 0" in str(z["note"])


def test_undefined_and_constant_maps_say_so(r3):
    undefined = configuration_map(
        r3, "min_relative", ["joint2", "joint3"], grid=4, task="spatial", progress=False
    )
    assert np.isnan(undefined.values).all()  # n = 3 < m = 6: singular everywhere
    assert "undefined at every grid point" in (undefined.degenerate or "")
    assert "undefined" in _texts(undefined.figure())
    const = configuration_map(r3, "manipulability", ["joint2", "joint3"], grid=4, task="wz")
    np.testing.assert_allclose(const.values, np.sqrt(3.0))  # J = [1 1 1]: w = sqrt(3)
    assert const.degenerate is not None and "constant (1.73205)" in const.degenerate
    varied = configuration_map(r3, "manipulability", ["joint2", "joint3"], grid=4, task="vx,vy")
    assert varied.degenerate is None and _texts(varied.figure()) == ""


def test_surface_plot_names_the_index_on_its_colorbar_not_on_a_crowded_z_axis(r3):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    m = configuration_map(
        r3, "relative_dynamic_locked_published:joint3", ["joint2", "joint3"], grid=9
    )
    fig = m.figure(surface=True)
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.canvas.draw()
    ax3d = next(ax for ax in fig.axes if hasattr(ax, "zaxis"))
    assert ax3d.get_zlabel() == ""
    bar = next(ax for ax in fig.axes if ax is not ax3d)
    label = bar.yaxis.label.get_window_extent(renderer)
    assert bar.get_ylabel() == f"{m.label} [1]"
    for tick in bar.yaxis.get_ticklabels():
        if tick.get_text():
            assert not tick.get_window_extent(renderer).overlaps(label)
    assert fig.bbox.contains(*label.p0) and fig.bbox.contains(*label.p1)  # not cut off
    assert not ax3d.get_window_extent(renderer).overlaps(bar.get_window_extent(renderer))


def test_tolerances_are_checked_as_in_analyze(r3):
    for bad in (-1.0, 1.0, float("nan"), "x"):
        with pytest.raises(FtpinError, match=r"rtol must be a real number in \[0, 1\)"):
            configuration_map(r3, "manipulability", ["joint2", "joint3"], grid=3, rtol=bad)


def test_joints_of_the_wrong_type(r3):
    for bad in (5, "joint2", None):
        with pytest.raises(FtpinError, match="list of two joints"):
            configuration_map(r3, "manipulability", bad, grid=3)  # type: ignore[arg-type]
    m = configuration_map(r3, "manipulability", np.array([1, 2]), grid=3, task="vx,vy")
    assert m.joints == ("joint2", "joint3")


@pytest.mark.parametrize(
    ("index", "match"),
    [
        ("min_relative:", r"after ':' must be an integer in 1\.\.2"),  # was min_relative:1
        ("worst_relative: ", r"after ':' must be an integer in 1\.\.2"),
        ("manipulability:", "takes no ':' argument"),  # was manipulability
        ("worst_relative:3", r"must be in 1\.\.2 for an arm of 3 joints"),
    ],
)
def test_an_index_with_an_empty_or_bad_argument_is_refused(index: str, match: str) -> None:
    arm = Arm.from_urdf(planar_3r_urdf(), tip="tool")
    with pytest.raises(ftpin.FtpinError, match=match):
        parse_map_index(index, arm)
    assert parse_map_index("min_relative", arm).f == 1


# ------------------------------------------------------------------ what the plots say
def _closed_form_condition_number(t2: np.ndarray, t3: np.ndarray) -> np.ndarray:
    """sigma_max / sigma_min of (6.10) by numpy's SVD; inf where sigma_min <= 1e-9 sigma_max."""
    s = np.linalg.svd(closed_form(t2, t3)["J"], compute_uv=False)
    with np.errstate(divide="ignore"):
        return np.where(s[..., 1] > 1e-9 * s[..., 0], s[..., 0] / s[..., 1], np.inf)


def test_condition_number_map_says_where_its_colour_scale_is_clipped(r3):
    """The 95th percentile and the maximum of the closed-form condition numbers on the grid
    are the top of the colour scale and the numbers the colour bar and the title state."""
    m = configuration_map(r3, "condition_number", ["joint2", "joint3"], grid=61, task="vx,vy")
    T2, T3 = np.meshgrid(m.x, m.y)
    cond = _closed_form_condition_number(T2, T3)
    finite = cond[np.isfinite(cond)]
    assert finite.size == 61 * 61 - 9  # theta2, theta3 in {0, +-180 deg}: singular
    top, high = np.quantile(finite, 0.95), finite.max()
    assert high > 7 * top  # the clipping hides most of the range: it must be said
    assert m.clip == pytest.approx(top, rel=1e-9)
    note = f"colour scale clipped at {top:.4g}, the 95th percentile; max {high:.4g}"
    assert m.clip_note == note
    for surface in (False, True):
        fig = m.figure(surface=surface)
        (bar,) = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
        assert bar.get_ylabel() == f"condition number [1]\n{note}"
        assert bar.get_ylim()[1] == pytest.approx(top, rel=1e-9)
        assert note in fig.axes[0].get_title()
    plain = configuration_map(r3, "manipulability", ["joint2", "joint3"], grid=9, task="vx,vy")
    assert plain.clip is None and plain.clip_note is None
    fig = plain.figure()
    assert "clipped" not in fig.axes[0].get_title() + fig.axes[1].get_ylabel()


def test_npz_holds_the_units_and_words(r3, tmp_path):
    """The joints' units from the URDF's joint types (one prismatic), the values' unit by hand:
    a relative index is a ratio [1]; the planar 3R's free-swinging index is w of two columns
    of J H^-1, J [m] over H [kg m^2]: [kg^-2 m^-2]."""
    from _robots import random_arm_urdf

    arm = Arm.from_urdf(random_arm_urdf(4, seed=2, prismatic=(1,)), tip="tool")
    urdf_types = re.findall(r'<joint name="j\d" type="(\w+)"', random_arm_urdf(4, 2, (1,)))
    assert urdf_types == ["revolute", "prismatic", "revolute", "revolute"]
    j0, j1, j3 = arm.joint_names[0], arm.joint_names[1], arm.joint_names[3]
    m = configuration_map(arm, f"relative:{j3}", [j1, j0], grid=3, task="position")
    m.save_npz(tmp_path / "m.npz")
    with np.load(tmp_path / "m.npz") as z:
        assert str(z["x_unit"]) == "m" and str(z["y_unit"]) == "rad"
        assert list(z["q_fixed_unit"]) == ["rad", "m", "rad", "rad"]
        assert str(z["values_unit"]) == "1"
        assert str(z["label"]) == f"relative manipulability, {j3}"
    m = configuration_map(r3, "dynamic_free:joint3", ["joint2", "joint3"], grid=3, task="vx,vy")
    m.save_npz(tmp_path / "r.npz")
    with np.load(tmp_path / "r.npz") as z:
        assert str(z["values_unit"]) == "kg^-2 m^-2"
        assert str(z["label"]) == "dynamic index, free-swinging, joint3"
        assert [str(z[k]) for k in ("x_unit", "y_unit")] == ["rad", "rad"]
