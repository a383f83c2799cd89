"""ftpin.physics.holding_workspace (docs/theory.md §9.5): the best holding margin per cell of
the post-failure workspace, checked against the closed-form inverse kinematics of the planar
2R left when joint 1 of a planar 3R locks and the closed-form holding torques of its rods
(written out here), and the identities of huge and tiny effort limits."""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_helpers import run

import ftpin
from ftpin import physics
from ftpin.robots import planar_3r_urdf

G = 9.81
IN_PLANE = (0.0, -G, 0.0)  # gravity along -y, in the plane of the rod arms (joints about z)


def rod_torques(q: np.ndarray, lengths: tuple[float, ...], mass: float) -> np.ndarray:
    """tau_i = m g times the horizontal levers from joint i to the centres of the links k >= i,
    for configurations ``(..., 3)`` (the m g l cos sums)."""
    phi = np.cumsum(q, axis=-1)
    L = np.asarray(lengths)
    x = np.concatenate([np.zeros((*q.shape[:-1], 1)), np.cumsum(L * np.cos(phi), -1)], -1)
    c = x[..., :-1] + 0.5 * L * np.cos(phi)
    return np.stack([mass * G * np.sum(c[..., i:] - x[..., i : i + 1], -1) for i in range(3)], -1)


def best_margin_by_ik(
    points: np.ndarray, t1: float, lengths: tuple[float, ...], mass: float, effort: np.ndarray
) -> np.ndarray:
    """max over the (at most two) configurations of the 2R (joints 2, 3) reaching ``points``
    ``(N, 2)`` with joint 1 at ``t1`` of min over joints 2, 3 of 1 - |tau_j| / tau_max,j."""
    l1, l2, l3 = lengths
    d = points - l1 * np.array([np.cos(t1), np.sin(t1)])
    c3 = (np.sum(d**2, 1) - l2**2 - l3**2) / (2 * l2 * l3)
    best = np.full(len(points), -np.inf)
    for sign in (1.0, -1.0):
        t3 = sign * np.arccos(np.clip(c3, -1, 1))
        t2 = np.arctan2(d[:, 1], d[:, 0]) - np.arctan2(l3 * np.sin(t3), l2 + l3 * np.cos(t3)) - t1
        q = np.stack([np.full_like(t2, t1), t2, t3], 1)
        tau = rod_torques(q, lengths, mass)
        best = np.maximum(best, np.min(1 - np.abs(tau[:, 1:]) / effort[1:], 1))
    return best


def test_best_margin_per_cell_is_the_2r_inverse_kinematics_optimum() -> None:
    lengths, mass, t1, h = (1.0, 0.8, 0.5), 3.0, 0.3, 0.1
    effort = np.array([100.0, 30.0, 6.0])
    arm = ftpin.Arm.from_urdf(planar_3r_urdf(lengths, mass), tip="tool")
    r = physics.holding_workspace(
        arm,
        {"joint1": t1},
        gravity=IN_PLANE,
        effort=effort,
        task="vx,vy",
        resolution=h,
        samples=1_000_000,
    )
    # cells well inside the annulus 0.3 < |p - p1| < 1.3 about joint 2 at p1
    p1 = lengths[0] * np.array([np.cos(t1), np.sin(t1)])
    rho = np.linalg.norm(r.centres - p1, axis=1)
    inner = np.flatnonzero((rho > 0.3 + h) & (rho < 1.3 - h))
    sub = (np.arange(21) / 20 - 0.5) * h  # a 21 x 21 scan of each cell
    offsets = np.stack(np.meshgrid(sub, sub), -1).reshape(-1, 2)
    gaps = []
    for i in inner:
        exact = best_margin_by_ik(r.centres[i] + offsets, t1, lengths, mass, effort)
        sup, spread = exact.max(), exact.max() - exact.min()
        gaps.append((sup - r.best[i]) / spread)
    # the sampled best is a sample's margin, so at most the cell's supremum, which the scan
    # misses by the margin's change over h/20 (a few % of its spread over the cell); ~2000
    # samples a cell come near the supremum (the gap shrinks as samples grow: 26 % of the
    # spread at worst over these cells with 400,000 samples, 6 % with 4,000,000)
    assert len(inner) > 350
    assert np.min(gaps) > -0.05 and np.max(gaps) < 0.25 and np.median(gaps) < 0.05
    # the annulus has area pi (1.3^2 - 0.3^2); its cells cover it to within its boundary cells
    area = np.pi * (1.3**2 - 0.3**2)
    boundary = 2 * np.pi * (1.3 + 0.3) * h * np.sqrt(2)
    assert abs(len(r.cells) * h**2 - area) < boundary


def test_share_held_is_one_or_zero_for_huge_or_tiny_limits() -> None:
    arm = ftpin.Arm.from_example("planar3r")
    kw = {"gravity": IN_PLANE, "resolution": 0.2, "samples": 20_000}
    huge = physics.holding_workspace(arm, ["joint2"], effort=[1e9] * 3, **kw)
    tiny = physics.holding_workspace(arm, ["joint2"], effort=[1e-9] * 3, **kw)
    assert huge.share == 1.0 and np.all(huge.best > 0.99)
    assert tiny.share == 0.0 and np.all(tiny.best < 0)
    np.testing.assert_array_equal(huge.cells, tiny.cells)  # W_F does not depend on the limits
    # default gravity -z is normal to the plane: no torque, every cell held with margin 1
    flat = physics.holding_workspace(arm, ["joint2"], resolution=0.2, samples=20_000)
    np.testing.assert_array_equal(flat.best, 1.0)


def test_planar3r_example_holds_where_the_closed_form_says() -> None:
    """The example's 10 kg, 1 m rods on 100 N m motors, joint 1 locked at its reference 0:
    joint 2 needs up to m g (1/2 + 3/2) = 196 N m, so only part of W_F can be held."""
    arm = ftpin.Arm.from_example("planar3r")
    h = 0.1
    r = physics.holding_workspace(arm, ["joint1"], gravity=IN_PLANE, resolution=h, samples=400_000)
    assert r.lock_values == (0.0,)
    rho = np.linalg.norm(r.centres - np.array([1.0, 0.0]), axis=1)
    inner = np.flatnonzero((rho > h) & (rho < 2 - h))
    sub = (np.arange(11) / 10 - 0.5) * h  # an 11 x 11 scan of each cell
    offsets = np.stack(np.meshgrid(sub, sub), -1).reshape(-1, 2)
    points = (r.centres[inner][:, None, :] + offsets).reshape(-1, 2)
    scan = best_margin_by_ik(points, 0.0, (1.0, 1.0, 1.0), 10.0, np.full(3, 100.0))
    scan = scan.reshape(len(inner), -1)
    # cells the scan decides: held everywhere in them, or nowhere
    everywhere, nowhere = np.all(scan >= 0, 1), np.all(scan < 0, 1)
    assert np.all(r.held[inner][everywhere]) and not np.any(r.held[inner][nowhere])
    decided = everywhere | nowhere
    assert np.mean(decided) > 0.8
    centre_share = np.mean(scan[:, scan.shape[1] // 2] >= 0)
    assert 0.7 < centre_share < 0.85  # 78 % of the inner cells are held at their centres
    assert abs(np.mean(r.held[inner]) - centre_share) <= np.mean(~decided)


def test_result_forms(tmp_path) -> None:
    arm = ftpin.Arm.from_example("planar3r")
    r = physics.holding_workspace(
        arm, {"joint3": 1.0}, gravity=IN_PLANE, resolution=0.25, samples=5000
    )
    d = json.loads(json.dumps(r.to_dict()))
    assert d["locked"] == {"joint3": 1.0} and d["share_held"] == r.share
    assert len(d["centres"]) == len(d["best_margin"]) == len(r.cells)
    assert "held (best holding margin >= 0)" in str(r) and "joint3 = 1" in str(r)
    r.save_npz(tmp_path / "h.npz")
    with np.load(tmp_path / "h.npz") as z:
        np.testing.assert_array_equal(z["best_margin"], r.best)
        np.testing.assert_array_equal(z["centres"], r.centres)
    r.plot(tmp_path / "h.png")
    assert (tmp_path / "h.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ftpin.FtpinError, match="exists"):
        r.plot(tmp_path / "h.png")
    with pytest.raises(ftpin.FtpinError, match=r"must end in \.npz"):
        r.save_npz(tmp_path / "h.txt")
    same = physics.holding_workspace(
        arm, {"joint3": 1.0}, gravity=IN_PLANE, resolution=0.25, samples=5000
    )
    np.testing.assert_array_equal(same.best, r.best)  # the seed repeats it


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"locked": ["elbow"]}, ftpin.UnknownJointError, "elbow"),
        ({"locked": {"joint1": 4.0}}, ftpin.ConfigurationError, "joint1.*within its limits"),
        ({"locked": {"joint1": float("nan")}}, ftpin.ConfigurationError, "joint1"),
        ({"resolution": 0.0}, ftpin.ResolutionError, "resolution"),
        ({"resolution": "fine"}, ftpin.ResolutionError, "resolution"),
        ({"resolution": 1e-6}, ftpin.LimitError, "MAX_WORKSPACE_CELLS"),
        ({"resolution": 100.0}, ftpin.ResolutionError, "coarser"),
        ({"samples": 0}, ftpin.ConfigurationError, "samples"),
        ({"samples": 10**9}, ftpin.LimitError, "MAX_HOLDING_SAMPLES"),
        ({"gravity": (0, float("nan"), 0)}, ftpin.PhysicsError, "gravity vector"),
        ({"effort": [1, 1]}, ftpin.ActuatorLimitError, "3 values"),
    ],
)
def test_bad_input_is_one_line_naming_it(kwargs, error, match) -> None:
    arm = ftpin.Arm.from_example("planar3r")
    args = {"locked": ["joint1"], "samples": 100, **kwargs}
    with pytest.raises(error, match=match) as info:
        physics.holding_workspace(arm, args.pop("locked"), **args)
    assert "\n" not in str(info.value)


# --------------------------------------------------------------------------- the CLI
def test_cli_over_workspace_equals_the_api(capsys, tmp_path) -> None:
    png, npz = tmp_path / "h.png", tmp_path / "h.npz"
    argv = ["map", "planar3r", "--index", "holding_margin", "--over-workspace", "--gravity"]
    code, out, err = run(
        capsys, *argv, "0,-9.81,0", "--lock", "joint1=30deg", "--resolution", "0.2",
        "--samples", "5000", "--seed", "4", "--png", png, "--npz", npz,
    )  # fmt: skip
    assert code == 0, err
    api = physics.holding_workspace(
        ftpin.Arm.load("planar3r"), {"joint1": np.radians(30)}, gravity=IN_PLANE,
        resolution=0.2, samples=5000, seed=4,
    )  # fmt: skip
    assert api.summary() in out and png.exists()
    with np.load(npz) as z:
        np.testing.assert_array_equal(z["best_margin"], api.best)


@pytest.mark.parametrize(
    ("extra", "named"),
    [
        (["--lock", "elbow"], "elbow"),
        (["--lock", "joint1=9"], "within its limits"),
        (["--lock", "joint1=x"], "is not a number"),
        (["--lock", "joint1", "--resolution", "-1"], "resolution"),
        (["--lock", "joint1", "--samples", "100000000"], "MAX_HOLDING_SAMPLES"),
        ([], "--lock"),
    ],
)
def test_cli_bad_input_exits_2_in_one_line(capsys, tmp_path, extra, named) -> None:
    argv = ["map", "planar3r", "--index", "holding_margin", "--over-workspace"]
    code, _, err = run(capsys, *argv, *extra, "--png", tmp_path / "h.png")
    assert code == 2 and named in err and err.count("\n") == 1
    assert not (tmp_path / "h.png").exists()
