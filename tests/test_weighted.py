"""Limit-weighted indices (docs/theory.md §3, *Limit-weighted indices*): ``analyze(...,
weighted="effort" | "velocity")``, the maps and the statistics.

Independent sources: the definitions written out in 40-digit arithmetic (mpmath) on the same
float64 J and H — w(J H⁻¹ T), w(J_A (H_AA)⁻¹ T_A), w(J_A (H⁻¹)_AA T_A), w((J H⁻¹ T)[:, A]),
w(J_R (H_RR)⁻¹[:, A] T_A), w(J diag(q̇_max)) and its minors —, identities (unit limits give the
unweighted bits; the half a weighting does not scale stays), and the Cauchy–Binet bound on how
far a weighted relative index can move.
"""

from __future__ import annotations

import re
from itertools import combinations

import mpmath as mp
import numpy as np
import pytest
from _reference_indices import exact
from _robots import random_arm_urdf, random_mixed_urdf

import ftpin
from ftpin import ActuatorLimitError, FtpinError, kernel
from ftpin.indices import INTOLERANT_TOL, SINGULAR_RTOL
from ftpin.physics import actuator_limits

EFFORTS = (87.0, 60.0, 45.0, 30.0, 12.0, 9.0, 4.0)  # [N m | N], unequal on purpose
VELOCITIES = (2.0, 2.5, 1.2, 3.0, 0.4, 5.0, 2.2)  # [rad/s | m/s]


def with_limits(xml: str, efforts=EFFORTS, velocities=VELOCITIES) -> str:  # type: ignore[no-untyped-def]
    """The URDF with the k-th ``<limit>``'s effort and velocity replaced, in order."""
    it = iter(range(len(efforts)))

    def put(match: re.Match[str]) -> str:
        k = next(it)
        return f'effort="{efforts[k]}" velocity="{velocities[k]}"'

    return re.sub(r'effort="[^"]*" velocity="[^"]*"', put, xml)


@pytest.fixture(scope="module")
def arm() -> ftpin.Arm:
    """A random 7-joint arm with a prismatic joint (4) and unequal limits."""
    return ftpin.Arm.from_urdf(with_limits(random_arm_urdf(7, seed=5, prismatic=(3,))), tip="tool")


# --------------------------------------------------------------------------- 40 digits
def _mp(a: np.ndarray) -> mp.matrix:
    return mp.matrix(np.asarray(a, dtype=float).tolist())


def _wedge(M: mp.matrix) -> mp.mpf:
    return mp.sqrt(abs(mp.det(M * M.T))) if M.cols >= M.rows else mp.mpf(0)


def _sub(M: mp.matrix, rows: list[int], cols: list[int]) -> mp.matrix:
    out = mp.matrix(len(rows), len(cols))
    for a, i in enumerate(rows):
        for b, j in enumerate(cols):
            out[a, b] = M[i, j]
    return out


def effort_exact(J, H, t, L=(), F=(), published=False) -> float:  # type: ignore[no-untyped-def]
    """w(J_R (H_RR)⁻¹[:, A] T_A) (or with (H⁻¹)_{R,A}), R the unlocked joints, A = R \\ F, in
    40-digit arithmetic; no failure: w(J H⁻¹ T)."""
    mp.mp.dps = 40
    m, n = J.shape
    Jm, Hm = _mp(J), _mp(0.5 * (H + H.T))
    R = [j for j in range(n) if j not in L]
    A = [j for j in R if j not in F]
    if published:
        X = _sub(Hm**-1, R, A)
    else:
        X = _sub(_sub(Hm, R, R) ** -1, list(range(len(R))), [R.index(j) for j in A])
    T = mp.diag([mp.mpf(float(t[j])) for j in A])
    return float(_wedge(_sub(Jm, list(range(m)), R) * X * T))


def velocity_exact(J, v, L=()) -> tuple[float, float, float, float]:  # type: ignore[no-untyped-def]
    """w(J V), w(J_A V_A), sigma_min and cond of J V, V = diag(v), in 40-digit arithmetic."""
    mp.mp.dps = 40
    m, n = J.shape
    JV = _mp(J) * mp.diag([mp.mpf(float(x)) for x in v])
    A = [j for j in range(n) if j not in L]
    sv = sorted(mp.svd_r(JV, compute_uv=False)[k] for k in range(m))
    return (
        float(_wedge(JV)),
        float(_wedge(_sub(JV, list(range(m)), A))),
        float(sv[0]),
        float(sv[-1] / sv[0]),
    )


FAILURES = [((2,), ()), ((), (3,)), ((1, 5), ()), ((), (0, 6)), ((4,), (1,)), ((0,), (2, 5))]


@pytest.mark.parametrize("task", ["position", "spatial"])
def test_effort_weighted_indices_against_40_digits(arm, task) -> None:
    Q = arm.sample(4, seed=11)
    t = np.array(EFFORTS)
    np.testing.assert_array_equal(actuator_limits(arm, "effort"), t)
    rep = ftpin.analyze(arm, Q, task=task, failures=2, weighted="effort")
    plain = ftpin.analyze(arm, Q, task=task, failures=2)
    scen = [(L, F) for L, F in FAILURES if len(L) + len(F) <= 7 - rep.m]
    names = arm.joint_names
    for k in range(len(Q)):
        J, H = rep.jacobian[k], rep.inertia[k]
        assert rep.dynamic_manipulability[k] == pytest.approx(effort_exact(J, H, t), rel=1e-10)
        for L, F in scen:
            Ln, Fn = [names[j] for j in L], [names[j] for j in F]
            if L and F:  # a mixed failure is a named scenario
                fr = ftpin.analyze(arm, Q[k], task=task, locked=Ln, free=Fn, weighted="effort")
                fr = fr.scenario
            else:
                fr = rep[k].failure(Ln, Fn)
            phys = effort_exact(J, H, t, L, F)
            pub = effort_exact(J, H, t, L, F, published=True)
            got = fr.dynamic_locked if not F else fr.dynamic_free if not L else fr.dynamic_mixed
            assert got == pytest.approx(phys, rel=1e-9), (L, F)
            if not F:
                assert fr.dynamic_locked_published == pytest.approx(pub, rel=1e-9)
            elif L:
                assert fr.dynamic_mixed_published == pytest.approx(pub, rel=1e-9)
            # the relative index of the weighted arm: rho_L of J, rho^u of J H^-1 T
            if not L:
                rel = phys / effort_exact(J, H, t)
            else:
                rel = exact(J, H, L, (), "relative") * phys / effort_exact(J, H, t, L)
            assert fr.relative_index == pytest.approx(rel, rel=1e-9)
    # torques scale only the dynamic indices: the kinematic ones are the unweighted bits
    for key in ("manipulability", "min_singular_value", "condition_number"):
        np.testing.assert_array_equal(getattr(rep, key), getattr(plain, key))
    for a, b in zip(rep.failures, plain.failures, strict=True):
        if not a.free:
            np.testing.assert_array_equal(a.relative_manipulability, b.relative_manipulability)


def test_velocity_weighted_indices_against_40_digits(arm) -> None:
    Q = arm.sample(4, seed=12)
    v = np.array(VELOCITIES)
    rep = ftpin.analyze(arm, Q, task="position", failures=2, weighted="velocity")
    plain = ftpin.analyze(arm, Q, task="position", failures=2)
    for k in range(len(Q)):
        J = rep.jacobian[k]
        for L in [(2,), (0, 4), (3, 6)]:
            w, wl, smin, cond = velocity_exact(J, v, L)
            fr = rep[k].failure([arm.joint_names[j] for j in L])
            assert rep.manipulability[k] == pytest.approx(w, rel=1e-10)
            assert rep.min_singular_value[k] == pytest.approx(smin, rel=1e-10)
            assert rep.condition_number[k] == pytest.approx(cond, rel=1e-10)
            assert fr.reduced_manipulability == pytest.approx(wl, rel=1e-9)
            assert fr.relative_manipulability == pytest.approx(wl / w, rel=1e-9)
        # rates scale only the kinematic indices: the dynamic ones stay, to rounding
        np.testing.assert_allclose(rep.dynamic_manipulability, plain.dynamic_manipulability,
                                   rtol=1e-12)  # fmt: skip
    for a, b in zip(rep.failures, plain.failures, strict=True):
        d = a.dynamic_locked if not a.free else a.dynamic_free
        ref = b.dynamic_locked if not b.free else b.dynamic_free
        np.testing.assert_allclose(d, ref, rtol=1e-10)


def test_one_configuration_is_its_row_of_the_batch(arm) -> None:
    Q = arm.sample(5, seed=2)
    for weighted in ("effort", "velocity"):
        batch = ftpin.analyze(arm, Q, failures=2, weighted=weighted)
        for k in (0, 3):
            one = ftpin.analyze(arm, Q[k], failures=2, weighted=weighted)
            assert one.to_dict()["failures"] == batch[k].to_dict()["failures"]
            assert one.dynamic_manipulability == batch.dynamic_manipulability[k]
            assert one.manipulability == batch.manipulability[k]


def test_unit_limits_give_the_unweighted_bits_and_the_default_is_unweighted(arm, panda) -> None:
    """Scales of 1 are exact (x / 1 = x, det E = 1 = 0.5 * 2): the weighted code path with
    unit limits reproduces today's numbers bit for bit, and so does the default."""
    Q = panda.sample(300, seed=4)
    J, H = panda.jacobian(Q, "position"), panda.inertia(Q)
    fails = [(S, ()) for S in combinations(range(7), 2)] + [((), (k,)) for k in range(7)]
    fails += [((1,), (3,)), ((0, 2), (5,))]
    base = kernel.evaluate(J, H, fails, rtol=SINGULAR_RTOL, tol=INTOLERANT_TOL)
    ones = np.ones(7)
    for scales in ({"torque_scale": ones}, {"rate_scale": ones}, {"rate_scale": ones,
                   "torque_scale": ones}):  # fmt: skip
        got = kernel.evaluate(J, H, fails, rtol=SINGULAR_RTOL, tol=INTOLERANT_TOL, **scales)
        np.testing.assert_array_equal(got.summary, base.summary)
        np.testing.assert_array_equal(got.fail, base.fail)
    Qa = arm.sample(20, seed=1)
    a = ftpin.analyze(arm, Qa, failures=2).to_dict()
    assert a == ftpin.analyze(arm, Qa, failures=2, weighted="none").to_dict()
    assert a["weighted"] is None and a["limits"] is None


def test_a_weighted_relative_index_moves_by_at_most_the_limit_spread_to_the_m(arm) -> None:
    """Cauchy–Binet: w(J_A V_A)^2 / w(J V)^2 sums the squared m-minors of J weighted by
    prod v_j^2 over their m columns, so rho' / rho lies in [kappa^-m, kappa^m], kappa =
    v_max / v_min: an exactly intolerant failure stays intolerant under every weighting, and
    the decisions can differ only for a relative index within that factor of the tolerance."""
    Q = arm.sample(200, seed=9)
    plain = ftpin.analyze(arm, Q, task="position", failures=2)
    kappa = max(VELOCITIES) / min(VELOCITIES)
    ratios = []
    for weighted in ("velocity",):
        rep = ftpin.analyze(arm, Q, task="position", failures=2, weighted=weighted)
        for a, b in zip(rep.failures, plain.failures, strict=True):
            if not a.free:
                ratios.append(a.relative_manipulability / b.relative_manipulability)
    r = np.concatenate(ratios)
    assert kappa**-3 <= r.min() < 1 < r.max() <= kappa**3
    assert r.max() / r.min() > 2  # the weighting does move them


def test_a_structurally_intolerant_failure_stays_intolerant_under_weighting(panda) -> None:
    """Panda, spatial task: the last joint turns about the flange axis, so swinging free it
    leaves the tool's rotation about that axis to nothing: exactly 0 weighted or not."""
    Q = panda.sample(50, seed=3)
    for weighted in (None, "effort", "velocity"):
        fr = ftpin.analyze(panda, Q, failures=1, weighted=weighted).failure(free=["panda_joint7"])
        assert fr.fault_intolerant.all() and (fr.dynamic_free == 0).all()


def test_maps_and_statistics_are_the_weighted_analysis(arm) -> None:
    cmap = ftpin.configuration_map(
        arm, "dynamic_locked:j3", ["j1", "j2"], grid=3, task="position", weighted="effort"
    )
    assert "effort-weighted" in cmap.label
    for i, y in enumerate(cmap.y):
        for j, x in enumerate(cmap.x):
            q = np.array(arm.q_ref)
            q[0], q[1] = x, y
            one = ftpin.analyze(arm, q, task="position", failures=1, weighted="effort")
            assert cmap.values[i, j] == one.failure(["j3"]).dynamic_locked
    Q = arm.sample(64, seed=7)
    st = ftpin.analysis.statistics_of(arm, Q, task="position", failures=1, weighted="velocity")
    rep = ftpin.analyze(arm, Q, task="position", failures=1, weighted="velocity")
    assert st.indices["manipulability"].min == rep.manipulability.min()
    assert st.weighted == "velocity" and st.units["manipulability"] == "m^3 s^-3"
    with pytest.raises(FtpinError, match="changes only the dynamic indices"):
        ftpin.configuration_map(arm, "manipulability", ["j1", "j2"], grid=3, weighted="effort")
    with pytest.raises(FtpinError, match="changes only the kinematic indices"):
        ftpin.configuration_map(arm, "dynamic_free:j2", ["j1", "j2"], grid=3, weighted="velocity")


def test_units_of_the_weighted_indices_take_the_joint_units_away(arm) -> None:
    """The limits carry the joints' units: J diag(q̇_max) has entries [m/s] or [1/s] on every
    joint type, J H⁻¹ T entries [m/s²] or [1/s²] — no 'mixed' unit, even with a prismatic
    joint (whose unweighted w is 'mixed' over the task 'vx,vy,wz')."""
    assert ftpin.analyze(arm, task="vx,vy,wz", failures=1).units.manipulability == "mixed"
    u = ftpin.analyze(arm, task="vx,vy,wz", failures=1, weighted="velocity").units
    assert (u.manipulability, u.min_singular_value, u.condition_number) == (
        "m^2 s^-3",
        "mixed",
        "mixed",
    )
    u = ftpin.analyze(arm, task="position", failures=1, weighted="effort").units
    assert u.dynamic == "m^3 s^-6"
    u = ftpin.analyze(arm, task="orientation", failures=1, weighted="velocity").units
    assert (u.manipulability, u.min_singular_value, u.condition_number) == ("s^-3", "s^-1", "1")


def test_missing_or_bad_limits_are_refused_naming_the_joints() -> None:
    mixed = ftpin.Arm.from_urdf(random_mixed_urdf(3), tip="tool")  # j2 is continuous, no limit
    with pytest.raises(ActuatorLimitError, match=r"missing in the URDF for joint\(s\) j2"):
        ftpin.analyze(mixed, weighted="effort")
    zero = ftpin.Arm.from_urdf(
        with_limits(random_arm_urdf(7, seed=5), efforts=(1, 0, 1, 0, 1, 1, 1)), tip="tool"
    )  # the URDF reader refuses a negative one
    with pytest.raises(ActuatorLimitError, match=r"j2 \(0\), j4 \(0\); each must be a pos"):
        ftpin.analyze(zero, weighted="effort")
    assert ftpin.analyze(zero, weighted="velocity").weighted == "velocity"  # its rates are fine
    with pytest.raises(FtpinError, match="weighted must be 'effort', 'velocity' or None"):
        ftpin.AnalysisRequest(weighted="torque")
    with pytest.raises(FtpinError, match="needs them"):
        ftpin.analyze(zero, weighted="effort", dynamics=False)


# --------------------------------------------------------------------------- the CLI
def _urdf_limits(path, joints, kind):  # type: ignore[no-untyped-def]
    """The ``<limit kind=...>`` of each joint, read from the URDF file with ElementTree."""
    import xml.etree.ElementTree as ET

    found = {j.get("name"): j.find("limit") for j in ET.parse(path).getroot().findall("joint")}
    return [None if found[j] is None else float(found[j].get(kind, "nan")) for j in joints]


def test_cli_weighted_effort_on_every_example_robot_data_arm(capsys) -> None:
    """Every example-robot-data arm states effort and velocity limits on its arm joints
    (read here from the URDF files directly): ``--weighted effort`` runs on each and reports
    those limits. None of them lacks the limits; the refusal is tested on a URDF that does."""
    from cli_helpers import run_json

    from ftpin import EXAMPLE_ROBOTS

    for name, robot in EXAMPLE_ROBOTS.items():
        out = run_json(capsys, ["analyze", name, "-f", "1", "--weighted", "effort", "--json"])
        assert out["weighted"] == "effort"
        urdf = _urdf_limits(robot.urdf_path, out["joints"], "effort")
        assert out["limits"] == pytest.approx(urdf, rel=1e-12), name
        assert all(v > 0 for v in urdf), name
        vel = _urdf_limits(robot.urdf_path, out["joints"], "velocity")
        assert all(v > 0 for v in vel), name


def test_cli_weighted_refusals_are_one_line_exit_2(capsys, tmp_path) -> None:
    from cli_helpers import run

    p = tmp_path / "mixed.urdf"
    p.write_text(random_mixed_urdf(3))
    code, out, err = run(capsys, "analyze", p, "--tip", "tool", "--weighted", "effort")
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert "j2" in err and "effort" in err
    z = tmp_path / "zero.urdf"
    z.write_text(with_limits(random_arm_urdf(7, seed=5), efforts=(1, 1, 1, 1, 1, 1, -1)))
    code, out, err = run(capsys, "analyze", z, "--tip", "tool")  # the reader refuses it
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert "'j7'" in err and "negative" in err
    z.write_text(with_limits(random_arm_urdf(7, seed=5), efforts=(1, 0, 1, 1, 1, 1, 1)))
    code, out, err = run(capsys, "analyze", z, "--tip", "tool", "--weighted", "effort")
    assert code == 2 and err.strip().splitlines()[-1].startswith("ftpin: error:"), err
    assert "j2 (0)" in err.strip().splitlines()[-1]
    code, out, err = run(capsys, "analyze", z, "--tip", "tool", "--weighted", "torque")
    assert code == 2 and "effort" in err and "velocity" in err
    npz = tmp_path / "m.npz"
    argv = ["--index", "manipulability", "--joints", "j1", "j2", "--grid", "3", "--npz", npz]
    code, _, err = run(capsys, "map", z, "--tip", "tool", "--weighted", "effort", *argv)
    assert code == 2 and "changes only the dynamic indices" in err, err
    assert not npz.exists()


def test_kernel_refuses_bad_scales(panda) -> None:
    Q = panda.sample(2, seed=1)
    J, H = panda.jacobian(Q), panda.inertia(Q)
    for bad in (np.ones(6), np.array([1, 1, 1, 0, 1, 1, 1.0]), np.full(7, np.nan), -np.ones(7)):
        for key in ("rate_scale", "torque_scale"):
            with pytest.raises(ftpin.ConfigurationError, match=f"{key} must be 7 finite positive"):
                kernel.evaluate(J, H, [((0,), ())], rtol=SINGULAR_RTOL, tol=INTOLERANT_TOL,
                                **{key: bad})  # fmt: skip
