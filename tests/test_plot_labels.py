"""Words and units on every axis and colour bar of the PNGs ftpin writes outside the workspace
and the viewer: maps (contour and mesh), statistics histograms, the trajectory heat map and the
safe-lock-angle plot (issue 22 item 9).

Each figure is caught as it is saved (``Figure.savefig``) and its labels read from the figure
object. The unit a label states is checked by dimensional analysis, not against ftpin's unit
table: the planar 3R built with every length times s (or every mass times c) changes a value of
unit kg^a m^b by the factor s^b (c^a); (a, b) are read from the label.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import ftpin
from ftpin.analysis import configuration_map, plot_histogram, statistics_of
from ftpin.motion import check_trajectory, safe_lock_angles
from ftpin.robots import planar_3r_urdf

S, C = 1.7, 2.3  # length and mass factors


@pytest.fixture
def saved(monkeypatch: pytest.MonkeyPatch) -> list:
    """The figures saved while the test runs (each ``Figure.savefig`` call's figure)."""
    from matplotlib.figure import Figure

    figures: list = []
    original = Figure.savefig

    def spy(self, *args, **kwargs):  # type: ignore[no-untyped-def]
        figures.append(self)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", spy)
    return figures


def _arms() -> dict[str, ftpin.Arm]:
    return {
        "base": ftpin.Arm.from_urdf(planar_3r_urdf(), tip="tool"),
        "long": ftpin.Arm.from_urdf(planar_3r_urdf(lengths=(S, S, S)), tip="tool"),
        "heavy": ftpin.Arm.from_urdf(planar_3r_urdf(mass=10.0 * C), tip="tool"),
    }


@pytest.fixture(scope="module")
def arms() -> dict[str, ftpin.Arm]:
    return _arms()


def _unit(label: str) -> tuple[int, int]:
    """(kg exponent, m exponent) of the ``[unit]`` a label ends its first line with."""
    found = re.search(r"\[([^\]]+)\]", label.splitlines()[0])
    assert found, f"no [unit] in {label!r}"
    unit = found.group(1)
    if unit == "1":
        return 0, 0
    assert re.fullmatch(r"(kg(\^-?\d+)?)?\s*(m(\^-?\d+)?)?", unit), f"not kg^a m^b: {unit!r}"
    kg = re.search(r"kg(?:\^(-?\d+))?", unit)
    m = re.search(r"(?<!k)m(?:\^(-?\d+))?", unit)
    return (int(kg.group(1) or 1) if kg else 0), (int(m.group(1) or 1) if m else 0)


def _words(label: str) -> str:
    """The words of a label before its unit; they must be words, not a code key."""
    words = label.split("[")[0].strip()
    assert re.search(r"[a-z]{4,}", words), f"no words in {label!r}"
    assert not re.search(r"[_:]", words), f"a code key, not words: {label!r}"
    return words


def _colour_bar(fig) -> str:  # type: ignore[no-untyped-def]
    bars = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
    assert len(bars) == 1
    return str(bars[0].get_ylabel())


def _check_scaling(base: np.ndarray, scaled: np.ndarray, factor: float, power: int) -> None:
    ok = np.isfinite(base) & np.isfinite(scaled) & (np.abs(base) > 1e-9)
    assert ok.sum() >= 5
    np.testing.assert_allclose(scaled[ok], base[ok] * factor**power, rtol=1e-7)


MAP_INDICES = (
    "manipulability",
    "min_singular_value",
    "condition_number",
    "dynamic_manipulability",
    "worst_relative",
    "min_reduced",
    "dynamic_free:joint3",
    "dynamic_locked:joint2",
    "relative_dynamic_free:joint3",
    "min_dynamic_locked",
)


@pytest.mark.parametrize("index", MAP_INDICES)
def test_map_colour_bar_states_words_and_the_unit_the_values_scale_with(
    index, arms, saved, tmp_path
):
    rng = (0.3, 2.6)  # away from the singular theta2, theta3 = 0
    maps = {
        k: configuration_map(
            a,
            index,
            ["joint2", "joint3"],
            grid=5,
            x_range=rng,
            y_range=rng,
            task="vx,vy",
            progress=False,
        )
        for k, a in arms.items()
    }
    maps["base"].plot(tmp_path / "c.png")
    maps["base"].plot(tmp_path / "s.png", surface=True)
    for fig in saved:
        label = _colour_bar(fig)
        _words(label)
        axes = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
        assert [ax.get_xlabel() for ax in axes] == ["joint2 [deg]"]
        assert [ax.get_ylabel() for ax in axes] == ["joint3 [deg]"]
    kg, m = _unit(_colour_bar(saved[0]))
    assert _unit(_colour_bar(saved[1])) == (kg, m)
    _check_scaling(maps["base"].values, maps["long"].values, S, m)
    _check_scaling(maps["base"].values, maps["heavy"].values, C, kg)


def test_histograms_name_the_index_in_words_with_the_unit_its_values_scale_with(
    arms, saved, tmp_path
):
    Q = arms["base"].sample(40, seed=3)
    stats = {
        k: statistics_of(a, Q, task="vx,vy", failures=1, progress=False) for k, a in arms.items()
    }
    names = list(stats["base"].indices)
    assert len(names) == 7  # w, sigma_min, cond, d, worst_relative:1, min_dynamic_*:1
    for i, name in enumerate(names):
        plot_histogram(stats["base"], name, tmp_path / f"h{i}.png")
    for name, fig in zip(names, saved, strict=True):
        (ax,) = fig.axes
        label = ax.get_xlabel()
        words = _words(label)
        f = name.partition(":")[2]
        if f:
            assert words.endswith(f", {f} failure" + ("s" if f != "1" else ""))
        assert ax.get_ylabel() == "number of configurations"
        kg, m = _unit(label)
        _check_scaling(stats["base"].values[name], stats["long"].values[name], S, m)
        _check_scaling(stats["base"].values[name], stats["heavy"].values[name], C, kg)
    wanted = {  # the example, written out by hand
        "worst_relative:1": "worst relative manipulability, 1 failure [1]",
        # w of 2 columns of J H^-1: J [m] over H [kg m^2] is [kg^-1 m^-1], its 2x2 minors:
        "min_dynamic_free:1": "minimum free-swinging dynamic index, 1 failure [kg^-2 m^-2]",
    }
    for name, text in wanted.items():
        assert saved[names.index(name)].axes[0].get_xlabel() == text


def test_trajectory_heat_map_and_lock_angle_plot_label_both_axes(saved, tmp_path):
    arm = ftpin.Arm.from_urdf(
        planar_3r_urdf().replace('type="revolute"', 'type="continuous"'), tip="tool"
    )
    s = np.linspace(0.0, 1.0, 12)
    Q = np.column_stack([1.2 * s, 0.5 + 1.1 * np.sin(3.0 * s), -1.3 + 1.7 * s])
    check_trajectory(arm, Q, 2.0 * s, task="vx,vy").plot(tmp_path / "heat.png")
    (heat,) = saved[0].axes
    assert heat.get_xlabel().endswith("[%]") and _words(heat.get_xlabel())
    assert heat.get_ylabel() == "locked joint(s)"
    assert [t.get_text() for t in heat.get_yticklabels()] == ["joint1", "joint2", "joint3"]
    P = np.column_stack([1.5 + 0.3 * np.cos(s[:5]), 0.2 + s[:5], np.zeros(5)])
    safe_lock_angles(arm, P, task="vx,vy", failures=2, step=math.radians(30)).plot(
        tmp_path / "sla.png"
    )
    assert len(saved[1].axes) == 6  # 3 single joints, 3 pairs
    for ax in saved[1].axes:
        for label in (ax.get_xlabel(), ax.get_ylabel()):
            assert re.fullmatch(r"[a-z][a-z0-9 ]+ \[(deg|%)\]", label), label


def test_plots_leave_the_callers_matplotlib_backend_alone(tmp_path):
    """ftpin's PNG writers draw on plain Figures: a caller's backend (a notebook's inline one)
    is the same after them (they used to switch pyplot to Agg)."""
    import matplotlib

    from ftpin.physics import holding_workspace
    from ftpin.workspace import completion_probability, failure_tolerant_workspace

    before = matplotlib.get_backend()
    matplotlib.use("svg")
    try:
        arm = ftpin.Arm.from_urdf(
            planar_3r_urdf().replace('type="revolute"', 'type="continuous"'), tip="tool"
        )
        s = np.linspace(0.0, 1.0, 8)
        Q = np.column_stack([1.2 * s, 0.5 + 1.1 * np.sin(3.0 * s), -1.3 + 1.7 * s])
        check_trajectory(arm, Q, 2.0 * s, task="vx,vy").plot(tmp_path / "heat.png")
        P = np.column_stack([1.5 + 0.3 * np.cos(s[:3]), 0.2 + s[:3], np.zeros(3)])
        safe_lock_angles(arm, P, task="vx,vy", step=math.radians(30)).plot(tmp_path / "l.png")
        ftw = failure_tolerant_workspace(arm, resolution=0.25)
        ftw.plot(tmp_path / "ftw.png")
        completion_probability(ftw, [0.2, 0.3, 0.5]).plot(tmp_path / "p.png")
        holding_workspace(arm, ["joint1"], resolution=0.25, samples=2000).plot(tmp_path / "h.png")
        assert matplotlib.get_backend() == "svg"
        assert all((tmp_path / f).read_bytes()[:4] == b"\x89PNG" for f in ("ftw.png", "h.png"))
    finally:
        matplotlib.use(before)
