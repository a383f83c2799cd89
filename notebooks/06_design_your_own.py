# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 6 · Design your own: worst-case optimisation, the structure family, a second criterion
#
# Equal fault tolerance is rare (notebook 4). For most (m, n, f) the designer's question is
# still well posed: *which arm has the best worst case?* This notebook designs an arm for
# a task the dissertation's method cannot serve and walks through the choices a designer makes:
#
# 1. the problem: maximise min_S ρ_S, a function of null(J) only (4.33)–(4.34), so a search
#    over subspaces (the Grassmannian), with the bound (4.37) as a yardstick;
# 2. the optimiser's answer, checked against random search, against a known equal design,
#    and against a closed form it turns out to have;
# 3. the answer realised as an arm: DH table → URDF → Pinocchio;
# 4. the **family** of arms with the same fault tolerance: column permutations give
#    different manipulators, sign flips the same one (§5.4);
# 5. picking one member by a **second criterion**: compactness, and how well the fault
#    tolerance survives moving away from the design posture.
#
# The running example: **position a tool point (m = 3) with n = 5 revolute joints, any two
# of which may fail** (f = 2 = r). Reading time about 15 minutes.

# %%
import itertools
import math
import tempfile
import warnings
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import ftpin
from ftpin import indices as ix
from ftpin.design import (
    equal_ft_existence,
    flip_joint,
    optimize_design,
    optimize_null_space,
    preserved_rows,
    structure_family,
    structure_signature,
    synthesize,
)
from ftpin.viz import FailureScene

np.set_printoptions(precision=4, suppress=True)
tmp = tempfile.TemporaryDirectory(prefix="ftpin_nb06_")  # deleted when the kernel ends
workdir = Path(tmp.name)
m, n, f = 3, 5, 2
print(equal_ft_existence(m, n, f).reason)
print("bound (4.37): sqrt(C(2,2)/C(5,2)) =", ix.worst_case_bound(n, m, f))

# %% [markdown]
# ## 6.1 The search space
#
# ρ_S depends on J only through its null space (4.33), so the design variable is an
# r-dimensional subspace of ℝⁿ, a point of the Grassmannian Gr(r, n). ftpin parametrises it
# by any full-rank n × r matrix X, with projector P = X(XᵀX)⁻¹Xᵀ and ρ_S² = det P[S, S]
# (4.34). The worst case min_S ρ_S is not smooth (the minimising set switches), so
# `optimize_null_space` first maximises a smooth soft-min with exact gradients from several
# seeded random starts, then polishes with a constrained solve (max t subject to
# ρ_S² ≥ t for every S). It is deterministic given the random seed.

# %%
res = optimize_null_space(m, n, f, seed=0, restarts=8)
print(f"optimum found: {res.value:.10f}   bound: {res.bound:.10f}   gap: {res.gap:.4f}")
print("worst case reached from each start:", np.round(res.start_values, 10))
rho_opt = ix.relative_manipulabilities(res.jacobian, 2)
print("its ten two-failure indices:", np.round(np.sort(rho_opt), 6))

# the obvious alternative: random search over null spaces
rng = np.random.default_rng(1)
X = rng.standard_normal((50_000, n, n - m))
Jr = np.swapaxes(
    np.linalg.qr(X, mode="complete")[0][..., n - m :], -1, -2
)  # rows span null(X)^perp
random_worst = ix.worst_case(Jr, 2).value
print(f"best of 50 000 random designs: {np.nanmax(random_worst):.6f}")

fig, ax = plt.subplots(figsize=(8, 3.6))
ax.hist(random_worst, bins=100, color="tab:gray", label="random null spaces")
ax.axvline(res.value, color="tab:green", lw=2, label=f"optimiser {res.value:.4f}")
ax.axvline(res.bound, color="tab:red", ls="--", label=f"bound (4.37) {res.bound:.4f}")
ax.set_yscale("log")
ax.set_xlabel(r"worst two-failure relative manipulability $\min_S \rho_S$ [1]")
ax.set_ylabel("designs")
ax.legend()
plt.show()

# %% [markdown]
# The optimiser beats 50 000 random designs by a wide margin and stays below the bound:
# no equal design exists, and the bound is not attained. Two checks of the optimiser itself:
#
# * where an equal design *does* exist it must find it: for (3, 6, 2) the answer is 1/√5
#   (notebook 4);
# * for r = 2 the answer has a recognisable form. The rows of N are n vectors in the plane
#   and ρᵢⱼ = |det[nᵢ; nⱼ]| = |nᵢ||nⱼ| |sin(φᵢ − φⱼ)| is the area they span. Equal norms
#   √(r/n) and the n lines spread evenly, π/n apart, give min ρᵢⱼ = (2/n) sin(π/n): for
#   n = 5, (2/5) sin 36° = 0.23511. (Among n lines two are at most π/n apart, which makes
#   this plausible; we do not prove it here, but the optimiser reproduces it for n = 4 … 7.)
#
# The same cell also shows how close other tasks without an equal design get to their
# bound: planar positioning with 5 joints and a 4-D task with 7 joints come within about
# 7 %, a fully spatial 8-joint arm reaches only about half of it.

# %%
eq = optimize_null_space(3, 6, 2, seed=0, restarts=4)
print(f"(3, 6, 2): {eq.value:.10f}   1/sqrt5 = {1 / math.sqrt(5):.10f}")
closed = {}
for nn in (4, 5, 6, 7):
    closed[nn] = optimize_null_space(nn - 2, nn, 2, seed=0, restarts=4).value
    expected = 2 / nn * math.sin(math.pi / nn)
    print(f"r = 2, n = {nn}: optimiser {closed[nn]:.10f}   (2/n) sin(pi/n) = {expected:.10f}")

# how far from the bound other tasks without an equal design end up (two failures)
others = {
    (mm, nn): optimize_null_space(mm, nn, 2, seed=0, restarts=3)
    for mm, nn in ((2, 5), (4, 7), (6, 8))
}
for (mm, nn), o in others.items():
    print(
        f"(m, n) = ({mm}, {nn}): best worst case {o.value:.4f}, bound {o.bound:.4f} "
        f"({o.value / o.bound:.0%} of it)"
    )

Nopt = ix.null_space(res.jacobian)  # (5, 2): the rows are points in the plane
ang = np.degrees(np.arctan2(Nopt[:, 1], Nopt[:, 0])) % 180
print("row norms of N:", np.linalg.norm(Nopt, axis=1), " sqrt(2/5) =", math.sqrt(2 / 5))
print(
    "directions of the rows (mod 180 deg), sorted:", np.sort(ang), " gaps:", np.diff(np.sort(ang))
)

# %% [markdown]
# ## 6.2 From the optimal null space to an arm
#
# Any J with the optimal null space has the same fault tolerance; `optimize_design` picks
# one whose columns are valid joint lines for the position task (unit axes, moments
# orthogonal, docs/theory.md §5), synthesises the DH table and packages the design. We emit
# it as URDF and measure it in Pinocchio.

# %%
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    design = optimize_design(m, n, f, kind="position", seed=0)
assert design.table is not None  # realised as an arm (a DH table), not a matrix only
print(design)
urdf, srdf = design.write(workdir / "optimal_3x5.urdf")
arm = ftpin.Arm.from_urdf(urdf)
J_arm = arm.jacobian(arm.q_ref, "position")
rho_arm = ix.relative_manipulabilities(J_arm, 2)
print(f"measured on the URDF in Pinocchio: worst two-failure rho = {rho_arm.min():.8f}")

# %% [markdown]
# ## 6.3 The family: permutations make new arms, sign flips do not
#
# Permuting the columns of J permutes the rows of N, so every ρ_S is carried to the
# permuted set: **the same fault tolerance**. But the joints are then connected in a
# different order along the chain, so the DH table, the links and the arm are different
# (§5.4). Negating a column only reverses a joint axis: the same arm, with α_{j−1}, α_j
# shifted by 180° and θ_j, d_j negated. A 5-joint design has 5! = 120 orderings (and 2⁵
# sign patterns each, all equivalent). `ftpin.design.structure_family` enumerates them all
# from the lines of the nominal spatial Jacobian and groups them by their link parameters
# (|α|, a); to compare the members by more than that, we also synthesise each ordering's
# full DH table (the same five lines in space, joined in another order).

# %%
J6 = design.table.jacobian()  # (6, 5) lines of the nominal design
fam = structure_family(J6, limit=2)
print(fam)
family = []
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    for perm in itertools.permutations(range(n)):
        p = list(perm)
        syn = synthesize(J6[:3, p], kind="position", complement=J6[3:, p], name="member")
        assert syn.table is not None  # every ordering of valid lines is a chain
        family.append((perm, syn.table))
length = np.array([sum(t.a) + sum(abs(x) for x in t.d) for _, t in family])
signatures = {structure_signature(t, decimals=6) for _, t in family}
print(len(family), "orderings,", len(signatures), "distinct DH tables up to axis reversals")
print(
    "total link length sum(a + |d|) from", length.min().round(3), "to", length.max().round(3), "m"
)

# the section 5.4 rules, on one member each
perm = (0, 1, 2, 4, 3)  # swap the last two joints
t_swap = dict(family)[perm]
kept = preserved_rows(perm)
print("swap joints 4 and 5 -> unchanged DH rows (new, old):", kept)
t_flip = flip_joint(design.table, 2)  # reverse the axis of joint 3
print(
    "flip joint 3: alpha_2, alpha_3 change by",
    np.round(np.degrees(np.subtract(t_flip.alpha, design.table.alpha))[1:3] % 360, 6),
    "deg; theta_3, d_3 ->",
    np.round([t_flip.theta[2], t_flip.d[2]], 4),
    "from",
    np.round([design.table.theta[2], design.table.d[2]], 4),
)

# %% [markdown]
# ## 6.4 A second criterion
#
# All 120 structures have the same worst case at the design posture, so fault tolerance
# alone cannot choose. Two criteria a designer cares about:
#
# * **compactness**: the total link length Σ(aᵢ + |dᵢ|) of the DH table;
# * **robustness of the fault tolerance**: the design is optimal at one posture; how much
#   of it is left when the joints move away? We average the worst two-failure ρ over 60
#   random postures around the nominal one, each joint offset by a normally distributed
#   angle of standard deviation σ = 15° (so about two offsets in three lie within ±15°).
#   This *does* depend on the order of the joints, because the order decides how the
#   lines move with q.

# %%
rng = np.random.default_rng(7)
dQ = np.radians(15.0) * rng.standard_normal((60, n))  # sigma = 15 deg per joint


def mean_worst(table, offsets):
    """Mean worst two-failure rho of a DH table over postures q_nominal + offsets."""
    Js = np.stack([table.jacobian(table.q_nominal + dq)[:3] for dq in offsets])
    return float(np.nanmean(ix.worst_case(Js, 2).value))


robust = np.array([mean_worst(t, dQ) for _, t in family])
best = int(np.argmax(robust))
compact = int(np.argmin(length))
pareto = [k for k in range(len(family)) if not np.any((length < length[k]) & (robust > robust[k]))]
for what, k in (("most robust", best), ("most compact", compact)):
    print(f"{what}: order {family[k][0]}, mean worst rho {robust[k]:.4f}, length {length[k]:.3f} m")
for k in sorted(pareto, key=lambda k: length[k]):
    print(f"  Pareto member: order {family[k][0]}, length {length[k]:.3f} m, rho {robust[k]:.4f}")
print(f"most robust / least robust ordering: {robust.max() / robust.min():.2f}")

fig, ax = plt.subplots(figsize=(7, 4.5))
ax.scatter(length, robust, s=18, color="tab:gray", label="the 120 orderings")
ax.scatter(length[pareto], robust[pareto], s=40, color="tab:orange", label="Pareto front")
ax.scatter(
    [length[best]],
    [robust[best]],
    s=120,
    marker="*",
    color="tab:green",
    label="most robust",
    zorder=3,
)
ax.axhline(res.value, color="tab:red", ls="--", lw=1, label="worst case at the design posture")
ax.set_xlabel("total link length sum(a + |d|) [m]")
ax.set_ylabel(r"mean worst two-failure $\rho$, $\sigma$ = 15$^\circ$ [1]")
ax.legend(fontsize=8)
plt.show()

# %% [markdown]
# No member keeps the design-posture optimum once the joints move (all points lie well
# below the dashed line: a local optimum is local), but the orderings differ widely in how
# much they keep: the best about 1.6 times as much as the worst. The few Pareto-optimal
# members are the real candidates; which one to build is a judgement (here a member with
# 96 % of the best one's robustness is about 40 % shorter). We take the most robust one.
# The chosen arm, emitted and shown with its worst pair of locked joints at the design
# posture. Only in an equal design are all pairs equally bad; here five of the ten pairs
# attain (2/5) sin 36° and the other five (2/5) sin 72° ≈ 0.380 (the rows of N are 36° or
# 72° apart). The single failures, by contrast, are all equal: every ρᵢ = √(2/5), the
# bound for f = 1, so the optimum is equally fault tolerant to one failure. With two joints
# locked, r − f = 0: no self-motion is left, and the report says so.

# %%
chosen = family[best][1].replace(name="ftpin_chosen_3x5")
urdf_c, _ = ftpin.urdf.write(chosen, workdir / "chosen_3x5.urdf")
arm_c = ftpin.Arm.from_urdf(urdf_c)
J_c = arm_c.jacobian(arm_c.q_ref, "position")
rep_c = ftpin.analyze(arm_c, task="position", failures=2)
print(rep_c)
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    scene = FailureScene.worst_failure(arm_c, arm_c.q_ref, 2, task="position")
print(scene.summary)
scene.show(mode="inline")

# %% [markdown]
# ## Summary
#
# * Where no equal design exists, maximise the worst case over null spaces; report it next
#   to the bound (4.37). For 5 joints positioning a point against any two failures:
#   (2/5) sin 36° ≈ 0.2351 against a bound of 0.3162.
# * Check an optimiser where the answer is known (1/√5 for (3, 6, 2)) and against random
#   search.
# * Column permutations of a design give a family of different arms with the same local
#   fault tolerance; sign flips give the same arm. Choose among them by what fault
#   tolerance alone does not see: size, and how the tolerance holds up away from the
#   design posture.
#
# ### Checks

# %%
s36 = 2 / 5 * math.sin(math.pi / 5)
# --- the optimum: below the bound, equal to the closed form (2/n) sin(pi/n) for r = 2
assert res.value <= res.bound + 1e-12 and res.gap > 0.05
assert math.isclose(res.value, s36, abs_tol=1e-6) and math.isclose(s36, 0.2351141, abs_tol=1e-7)
assert all(math.isclose(closed[nn], 2 / nn * math.sin(math.pi / nn), abs_tol=1e-6) for nn in closed)
assert np.allclose(np.linalg.norm(Nopt, axis=1), math.sqrt(2 / 5), atol=1e-5)
assert np.allclose(np.diff(np.sort(ang)), 36.0, atol=1e-3)
# --- the prose: five pairs at (2/5) sin 36 deg, five at (2/5) sin 72 deg; every single
#     failure at sqrt(2/5), the bound for f = 1
assert np.allclose(np.sort(rho_opt), [s36] * 5 + [2 / 5 * math.sin(2 * math.pi / 5)] * 5, atol=1e-6)
assert np.allclose(ix.relative_manipulabilities(res.jacobian, 1), math.sqrt(2 / 5), atol=1e-6)
assert math.isclose(ix.worst_case_bound(5, 3, 1), math.sqrt(2 / 5))
# --- other tasks: (2, 5) and (4, 7) within 7 % of their bound, (6, 8) about half of it
share_of_bound = {key: o.value / o.bound for key, o in others.items()}
assert share_of_bound[(2, 5)] > 0.92 and share_of_bound[(4, 7)] > 0.92
assert 0.45 < share_of_bound[(6, 8)] < 0.55
# --- the optimiser finds the equal design where it exists, and beats random search
assert math.isclose(eq.value, 1 / math.sqrt(5), abs_tol=1e-6)
assert np.nanmax(random_worst) < res.value
assert all(0 < o.value < o.bound - 1e-3 for o in others.values())  # none of them is equal
# --- the emitted URDF, measured in Pinocchio, has the designed worst case
assert math.isclose(rho_arm.min(), res.value, abs_tol=1e-6)
# --- every member of the family keeps the fault tolerance at its nominal posture
ref = np.sort(ix.relative_manipulabilities(J6[:3], 2))
for _, t in family[::7]:
    assert np.allclose(np.sort(ix.relative_manipulabilities(t.jacobian()[:3], 2)), ref, atol=1e-8)
# --- section 5.4: a sign flip is the same arm (rule on alpha, theta, d; same rho),
#     kept-in-order rows are unchanged by a permutation
assert np.allclose(
    np.degrees(np.subtract(t_flip.alpha, design.table.alpha))[1:3] % 360, 180.0, atol=1e-6
)
assert math.isclose(t_flip.theta[2], -design.table.theta[2], abs_tol=1e-9)
assert math.isclose(t_flip.d[2], -design.table.d[2], abs_tol=1e-9)
assert np.allclose(np.sort(ix.relative_manipulabilities(t_flip.jacobian()[:3], 2)), ref, atol=1e-8)
assert structure_signature(t_flip, decimals=6) == structure_signature(design.table, decimals=6)
assert len(signatures) == 120 and fam.structures == 120 and fam.variants == 120 * 2**5
for new, old in kept:
    assert np.allclose(
        [t_swap.alpha[new], t_swap.a[new], t_swap.d[new]],
        [design.table.alpha[old], design.table.a[old], design.table.d[old]],
        atol=1e-6,
    )
# --- the chosen arm: the most robust member, emitted; Pinocchio agrees with its DH table
assert robust[best] == robust.max() and best in pareto
assert 1.5 < robust.max() / robust.min() < 1.7  # "about 1.6 times"
assert any(robust[k] >= 0.95 * robust[best] and length[k] <= 0.65 * length[best] for k in pareto)
assert np.allclose(J_c, chosen.jacobian()[:3], atol=1e-9)
assert math.isclose(rep_c.worst_case[2].relative_manipulability, res.value, abs_tol=1e-6)
assert len(scene.locked) == 2 and "<script src=" not in scene.to_html()
print("notebook 6: all checks passed")

# %% [markdown]
# ## Exercises
#
# Solutions in the collapsed cell below, each checked against a closed form or a limit.
#
# 1. **A fully spatial 8-joint arm.** For m = 6, n = 8 (r = 2) and two failures, predict the
#    best worst case from the r = 2 closed form (2/n) sin(π/n), and compare it with the
#    bound (4.37) and with the optimiser's answer in `others`.
# 2. **Build the optimum by hand.** Put the five rows of an n × 2 matrix N at the angles
#    0°, 36°, 72°, 108°, 144°, each of length √(2/5). Check that N has orthonormal columns,
#    take J with rows spanning the orthogonal complement, and compute its ten ρᵢⱼ with ftpin.
#    Which values appear, and how often?
# 3. **Robustness at small offsets.** Repeat the robustness measure of §6.4 for the most
#    robust ordering with σ = 1° and σ = 0.1° instead of 15°. What must the mean worst ρ
#    approach as σ → 0, and why?

# %% [markdown]
# ### Solutions

# %% tags=["hide-cell"] jupyter={"source_hidden": true, "outputs_hidden": true}
# 1. (2/8) sin(pi/8) = 0.0957, about half of the bound sqrt(C(2,2)/C(8,2)) = sqrt(1/28) = 0.189
pred_68 = 2 / 8 * math.sin(math.pi / 8)
o68 = others[(6, 8)]
print(f"predicted {pred_68:.6f}, optimiser {o68.value:.6f}, bound {o68.bound:.6f}")
assert math.isclose(others[(6, 8)].value, pred_68, abs_tol=1e-6)
assert math.isclose(others[(6, 8)].bound, math.sqrt(1 / 28), rel_tol=1e-12)

# 2. N^T N = (2/5) sum of [cos^2, cs; cs, sin^2] over five evenly spread angles = I; the ten
#    rho_ij = (2/5) |sin(phi_i - phi_j)|: five at (2/5) sin 36 deg, five at (2/5) sin 72 deg
phi = np.radians(np.arange(5) * 36.0)
N_hand = math.sqrt(2 / 5) * np.column_stack([np.cos(phi), np.sin(phi)])
J_hand = np.linalg.svd(N_hand.T)[2][2:]  # 3 x 5: rows spanning the complement of col(N)
rho_hand = np.sort(ix.relative_manipulabilities(J_hand, 2))
print("N^T N =", np.round(N_hand.T @ N_hand, 12).tolist(), " rho_ij:", np.round(rho_hand, 6))
assert np.allclose(N_hand.T @ N_hand, np.eye(2), atol=1e-12)
assert np.allclose(rho_hand, [s36] * 5 + [2 / 5 * math.sin(2 * math.pi / 5)] * 5, atol=1e-12)

# 3. as sigma -> 0 the postures approach the design posture, where the worst case is the
#    optimum (2/5) sin 36 deg: the mean must converge to it
small = {s: mean_worst(family[best][1], dQ * s / 15.0) for s in (1.0, 0.1)}
print({s: round(v, 6) for s, v in small.items()}, " optimum:", round(s36, 6))
assert abs(small[0.1] - s36) < abs(small[1.0] - s36) < 0.03
assert abs(small[0.1] - s36) < 0.003
tmp.cleanup()
