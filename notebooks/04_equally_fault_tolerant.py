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
# # 4 · Equally fault-tolerant arms (dissertation chapter 5)
#
# Notebook 1 ended with a design target: the worst-case relative manipulability can never
# exceed √(C(r, f)/C(n, f)) (4.37), and an arm reaches it exactly when **every** ρ_S with
# |S| = f is equal (5.1). The dissertation calls such an arm *equally fault tolerant* to f
# failures. This notebook teaches
#
# 1. why equal fault tolerance to two failures is rare: the structure of the null-space
#    projector (5.2)–(5.5), the dissertation's integer test (5.6)–(5.7), and what it misses;
# 2. the existence table for task dimensions m = 2 … 6;
# 3. the dissertation's 6-joint designs for 3-dimensional tasks, (5.8)–(5.11), with DH tables, and
#    why a planar arm with orientation cannot be one;
# 4. a design the dissertation missed: a **10-joint arm for a 5-dimensional task** in which any two
#    joints may fail;
# 5. the whole pipeline: design Jacobian → DH table → URDF → Pinocchio, where the numbers
#    are measured again, with MeshCat views.
#
# Reading time about 20 minutes.

# %%
import math
import tempfile
import warnings
from itertools import combinations, product
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import ftpin
from ftpin import indices as ix
from ftpin.design import (
    clebsch_graph,
    equal_ft_design,
    equal_ft_existence,
    equal_ft_summary,
    existence_table,
    paley_conference_matrix,
    seidel_matrix,
    synthesize,
)
from ftpin.viz import FailureScene

np.set_printoptions(precision=4, suppress=True)
tmp = tempfile.TemporaryDirectory(prefix="ftpin_nb04_")  # deleted when the kernel ends
workdir = Path(tmp.name)  # emitted URDFs go here


# %% [markdown]
# ## 4.1 What equal fault tolerance forces on the null space
#
# Recall ρ_S² = det P_N[S, S] with P_N = N Nᵀ (4.34). Equal fault tolerance to one failure
# fixes the diagonal: pᵢᵢ = ρᵢ² = r/n. By the dissertation's Theorem 4, equal fault tolerance to
# f ≥ 2 failures implies it for 1, …, f, so every 2 × 2 principal minor is also fixed
# (5.2): (r/n)² − pᵢⱼ² = r(r − 1)/(n(n − 1)). Hence every off-diagonal entry has the same
# magnitude, and after flipping signs of columns of J (which changes nothing) (5.3)
#
# P_N = a I + b S,  a = r/n,  b = −(1/n) √(r(n − r)/(n − 1)),
#
# with S a symmetric matrix of ±1 off the diagonal and 0 on it (a *Seidel matrix*).
# P_N is a projector, P_N² = P_N; reading off an off-diagonal entry gives (5.4)
# b = 2ab + q b², i.e. (5.5) q = (1 − 2a)/b must be the integer n₁ − n₂ − 1 counting the
# signs in a column of S. With n = m + r this is (5.6)
#
# q = (r − m) √((r + m − 1)/(m r)),
#
# and since m q² = r² − (m + 1) r − m(m − 2) + m²(m − 1)/r, **r must divide m²(m − 1)** (5.7).
# A handful of redundancies survive, computed here from (5.6)–(5.7) directly. (For m = 2,
# r = 4 the dissertation prints q = √5/2; (5.5) and (5.6) both give √10/2 ≈ 1.58. Either way it is
# not an integer, so the conclusion stands.)


# %%
def integer_test_5_7(m):
    # (5.7): r | m^2 (m - 1); (5.6): q integer; r = 1 cannot tolerate two failures
    cands = [r for r in range(1, m * m * (m - 1) + 1) if (m * m * (m - 1)) % r == 0]
    q = {r: (r - m) * math.sqrt((r + m - 1) / (m * r)) for r in cands}
    return cands, [r for r in cands if abs(q[r] - round(q[r])) < 1e-9], q


for m in range(2, 7):
    cands, ints, q = integer_test_5_7(m)
    print(
        f"m = {m}: r | {m * m * (m - 1):3d} -> r in {cands};  integer q for r in {ints} "
        f"(q = {[round(q[r], 3) for r in ints]})"
    )

# %% [markdown]
# The integer test is **necessary, not sufficient**. P_N = aI + bS is a projector exactly when
# S has only two eigenvalues; the columns of J, after orthonormalising its rows, then form
# an *equiangular tight frame* of n lines in ℝᵐ. Two classical facts decide most cases
# (ftpin's `existence` module states the full reasoning for every (m, n, f)):
#
# * if n = 2m (r = m, q = 0), S² = (n − 1)I: S is a **symmetric conference matrix**, which
#   exists only if n ≡ 2 (mod 4) and n − 1 is a sum of two squares (Belevitch);
#   n = 4 (m = 2) and n = 8 (m = 4) fail, **n = 6 (m = 3) and n = 10 (m = 5) work**
#   (Paley's construction from the finite fields GF(5) and GF(9));
# * otherwise the two eigenvalues of S must be odd integers (Lemmens–Seidel), and there are
#   at most m(m + 1)/2 equiangular lines in ℝᵐ (Gerzon).
#
# The dissertation combined the integer test with attempts to construct N, and concluded that
# no design exists for m = 4, 5 or 6. For m = 4 that is right; for m = 5 it is wrong (n = 10
# exists, §4.4 below) and for m = 6 a 6 × 16 Jacobian exists (the Clebsch graph), realised in
# §4.5 as an arm with 12 revolute and 4 prismatic joints (whether 16 revolute joints can
# realise it is open: docs/theory.md §8.4). The smallest case can be settled
# by brute force: no Seidel matrix of order 4 squares to 3I, so no 2 × 4 Jacobian is
# equally fault tolerant to two failures (the dissertation's m = 2 result).

# %%
pairs = list(combinations(range(4), 2))
squares = 0
for signs in product((-1, 1), repeat=len(pairs)):  # all 64 Seidel matrices of order 4
    S = np.zeros((4, 4))
    for (i, j), s in zip(pairs, signs, strict=True):
        S[i, j] = S[j, i] = s
    squares += np.allclose(S @ S, 3 * np.eye(4))
print("Seidel matrices of order 4 with S^2 = 3 I:", squares)

table = existence_table(ms=range(2, 7), n_max=20, fs=(2,))
status = {(e.m, e.n): e.status for e in table}
for m in range(2, 7):
    found = [n for n in range(m + 2, 21) if status.get((m, n)) == "exists"]
    opened = [n for n in range(m + 2, 21) if status.get((m, n)) == "open"]
    print(
        f"m = {m}: equally fault tolerant to 2 failures for n in {found or 'none'}"
        + (f", open: {opened}" if opened else "")
    )
print()
print(equal_ft_existence(5, 10, 2))

# %%
code_of = {"none": 0, "open": 1, "exists": 2}
grid = np.full((5, 19), np.nan)
for (m, n), st in status.items():
    if 2 <= n <= 20:
        grid[m - 2, n - 2] = code_of[st]
fig, ax = plt.subplots(figsize=(11, 3.2))
ax.imshow(
    grid,
    cmap=plt.matplotlib.colors.ListedColormap(["#dddddd", "#f6c85f", "#2a9d8f"]),
    vmin=-0.5,
    vmax=2.5,
    aspect="auto",
    extent=(1.5, 20.5, 6.5, 1.5),
)
for (m, n), st in status.items():
    if st == "exists":
        ax.text(n, m, "✓", ha="center", va="center", color="w", fontsize=12)
ax.set_xlabel("joints n")
ax.set_ylabel("task dimension m")
ax.set_xticks(range(2, 21))
ax.set_title(
    "An m x n Jacobian equally fault tolerant to two failures:\n"
    "exists (green), open (amber), none (grey)",
    fontsize=10,
)
plt.show()

# %% [markdown]
# ## 4.2 The dissertation's design for 3-dimensional tasks: (5.8)
#
# For m = 3, r = 3 (n = 6), a = 1/2 and |b| = 1/(2√5): the six rows of N have norm
# ρᵢ = 1/√2 and make angles with cos = |b|/a = 1/√5 with each other. Geometrically
# (Figure 5.2) they are the north pole and a regular pentagon at latitude
# 90° − arccos(1/√5) on a sphere of radius 1/√2: the six **diagonals of an icosahedron**,
# the largest set of equiangular lines in ℝ³. Every single failure leaves ρᵢ = 1/√2 and
# every double failure ρᵢⱼ = √(a² − b²) = 1/√5, the bound √(C(3,2)/C(6,2)) = √(3/15).
# The dissertation's (5.8), written out:

# %%
r5 = math.sqrt(5.0)
c1, c2 = math.sqrt((5 + r5) / 20), math.sqrt((5 - r5) / 20)
u, v, t = (r5 - 1) / (2 * math.sqrt(10)), (r5 + 1) / (2 * math.sqrt(10)), 1 / math.sqrt(10)
N58 = np.array(
    [
        [0, 0, 1 / math.sqrt(2)],
        [0, math.sqrt(2 / 5), t],
        [-c1, u, t],
        [-c2, -v, t],
        [c2, -v, t],
        [c1, u, t],
    ]
)
print("N^T N = I:", np.allclose(N58.T @ N58, np.eye(3)))
P = N58 @ N58.T
print("P_N (5.3):\n", P)
rho1 = np.sqrt(np.diag(P))
rho2 = np.array([math.sqrt(np.linalg.det(P[np.ix_(S, S)])) for S in combinations(range(6), 2)])
print("rho_i  =", rho1, " 1/sqrt2 =", 1 / math.sqrt(2))
print("rho_ij in [", rho2.min(), ",", rho2.max(), "]  1/sqrt5 =", 1 / r5)

fig = plt.figure(figsize=(5, 5))
ax = fig.add_subplot(projection="3d")
uu, vv = np.meshgrid(np.linspace(0, 2 * np.pi, 40), np.linspace(0, np.pi, 20))
R = 1 / math.sqrt(2)
ax.plot_wireframe(
    R * np.cos(uu) * np.sin(vv), R * np.sin(uu) * np.sin(vv), R * np.cos(vv), lw=0.3, color="0.7"
)
ax.scatter(*N58.T, s=60, color="tab:red")
for k, p in enumerate(N58):
    ax.text(*(1.12 * p), str(k + 1))
    ax.plot(*np.array([-p, p]).T, color="tab:red", lw=0.8)
ax.set_box_aspect((1, 1, 1))
ax.set_title("Rows of N (5.8): Figure 5.2", fontsize=10)
plt.show()

# %% [markdown]
# Any J with this null space has the same fault tolerance, e.g. (5.9); permuting rows of N
# or negating them gives the rest of the family. To be an *arm*, each column of the full
# 6 × n spatial Jacobian must be the Plücker line of a joint axis, (mᵢ; zᵢ) with unit zᵢ and
# mᵢ ⊥ zᵢ (docs/theory.md §5). A positional design fixes the moments and leaves the axes to be
# completed (5.10); an orientational one fixes the unit axes (5.11). From consecutive
# lines the DH parameters follow (common normals). ftpin's `synthesize` does that; on the
# dissertation's own (5.10), rounded to 4 decimals and therefore projected onto the nearest valid
# lines (by < 10⁻⁴), it reproduces the |α| and a columns of **Table 5.1**:

# %%
J510 = np.array(
    [
        [1, -0.4472, -0.4472, -0.4472, -0.4472, -0.4472],
        [0, 0.0788, 0.4600, -0.8231, 0.8717, -0.5873],
        [0, -0.8910, 0.7671, -0.3502, -0.2005, 0.6746],
        [0, 0.1735, 0.7171, 0.8787, 0.8898, 0.7956],
        [0, 0.9848, 0.6970, -0.4774, 0.4564, -0.6058],
        [1, 0, 0, 0, 0, 0],
    ]
)
table51 = {
    "alpha": [90, -35.8, 72.7, 55.7, 64.4, 0],  # the dissertation's Table 5.1
    "a": [0.7175, 0.1875, 1.5783, 1.9165, 1.7179, 1.0000],
}
with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # "projected onto lines"
    syn510 = synthesize(J510, kind="spatial")
print(syn510.table)
print("largest projection of a rounded column onto a line:", syn510.max_projection)
print(
    "|alpha| ftpin:",
    np.round(np.abs(np.degrees(syn510.table.alpha)), 2),
    " dissertation:",
    np.abs(table51["alpha"]),
)
print("a      ftpin:", np.round(syn510.table.a, 4), " dissertation:", table51["a"])
print(
    "rho_ij of the positional rows of (5.10):",
    np.unique(np.round(ix.relative_manipulabilities(J510[:3], 2), 4)),
)


# %% [markdown]
# **A planar arm with orientation cannot do this** (the argument after (5.9)): for a planar
# nR arm with task (x, y, yaw) the yaw row of J is all ones. Choose the equal-fault-tolerant
# null space in the form (5.8) up to signs and order: its last column has one entry
# ±1/√2 and five entries ±1/√10. The row of ones times that column would have to vanish:
# ±1/√2 + k/√10 = 0 for an integer k, i.e. k = ±√5, irrational. So no planar arm is
# equally fault tolerant to two failures if orientation is part of its task.
#
# ## 4.3 ftpin's designs, emitted and measured in Pinocchio
#
# `ftpin.design.equal_ft_design(3, kind="position")` builds the positional arm from the same
# null space, synthesises its DH table, and `design.write` emits a URDF (with an SRDF whose
# group state `nominal` is the design configuration). Loading that file back with
# `ftpin.Arm.from_urdf` and computing Pinocchio's Jacobian closes the loop: the numbers
# below are measured on the URDF, not on the design matrix.


# %%
def emit_and_measure(design, filename):
    urdf, _srdf = design.write(workdir / filename)
    arm = ftpin.Arm.from_urdf(urdf)  # picks up <stem>.srdf: q_ref = nominal
    J = arm.jacobian(arm.q_ref, task=design.task)
    return arm, J


designs, arms, jacs = {}, {}, {}
for kind in ("position", "orientation"):
    designs[kind] = equal_ft_design(3, kind=kind)
    arms[kind], jacs[kind] = emit_and_measure(designs[kind], f"equal_ft_3x6_{kind}.urdf")
    rho_1 = ix.relative_manipulabilities(jacs[kind], 1)
    rho_2 = ix.relative_manipulabilities(jacs[kind], 2)
    print(
        f"{kind:11s}: URDF in Pinocchio at q_nominal ({arms[kind].reference_source}): "
        f"rho_i in [{rho_1.min():.6f}, {rho_1.max():.6f}], "
        f"rho_ij in [{rho_2.min():.6f}, {rho_2.max():.6f}]"
    )
print()
print(designs["position"].table)

# %% [markdown]
# The positional arm with joints 2 and 5 locked. Red rings and padlocks mark the locked
# joints; the blue ellipsoid is the tool's velocity ellipsoid before the failure, the
# purple one after; the animation is the self-motion still available with the tool held
# still: r − f = 1 degree of redundancy is left.

# %%
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    scene3 = FailureScene(
        arms["position"], arms["position"].q_ref, locked=["joint2", "joint5"], task="position"
    )
print(scene3.summary)
scene3.show(mode="inline")

# %% [markdown]
# ## 4.4 New: a 10-joint arm for 5-dimensional tasks
#
# For m = 5 the dissertation's test leaves r = 5 (n = 10, q = 0), which it rejected. But a
# symmetric conference matrix of order 10 exists: Paley's, from the field GF(9). With it
# P_N = I/2 + S/6 (a = 1/2, b = ±1/6) is a rank-5 projector, and every two-failure index is
#
# ρᵢⱼ = √(a² − b²) = √(1/4 − 1/36) = √2/3 = √(C(5, 2)/C(10, 2)) = √(10/45) ≈ 0.4714,
#
# the bound (4.37): **any two of the ten joints may fail** and the arm keeps the same,
# optimal dexterity. We check the matrix's defining properties independently, then realise
# it for the task (vx, vy, vz, wx, wy) (a tool that is positioned and tilted but free to
# spin about the world z axis, like a drill or a nozzle pointing along z), emit it and
# measure it in Pinocchio.

# %%
S10 = paley_conference_matrix(9).astype(float)
print(
    "S symmetric, zero diagonal, +-1 elsewhere:",
    np.allclose(S10, S10.T),
    np.all(np.diag(S10) == 0),
    np.all(np.abs(S10[~np.eye(10, dtype=bool)]) == 1),
)
print("S^2 = 9 I:", np.allclose(S10 @ S10, 9 * np.eye(10)))
for sign in (+1, -1):
    P10 = np.eye(10) / 2 + sign * S10 / 6
    print(
        f"P = I/2 {'+' if sign > 0 else '-'} S/6: idempotent {np.allclose(P10 @ P10, P10)}, "
        f"rank {np.linalg.matrix_rank(P10)}"
    )

d10 = equal_ft_design(5)
print(str(d10).split("\n")[0], "|", d10.notes[0])
arm10, J10 = emit_and_measure(d10, "equal_ft_5x10.urdf")
rho10 = ix.relative_manipulabilities(J10, 2)
print(
    f"URDF in Pinocchio, task {d10.task.name}: all {rho10.size} two-failure indices in "
    f"[{rho10.min():.8f}, {rho10.max():.8f}];  sqrt(10/45) = {math.sqrt(10 / 45):.8f}"
)
print(
    "single failures:",
    np.unique(np.round(ix.relative_manipulabilities(J10, 1), 8)),
    " 1/sqrt2 =",
    1 / math.sqrt(2),
)
print(d10.table)

# the SRDF written next to the URDF records the design's task and nominal posture: the arm
# knows both (the CLI's `ftpin analyze equal_ft_5x10.urdf` uses them by default)
print("arm10.default_task =", arm10.default_task, "| q_ref from", arm10.reference_source)
rep10 = ftpin.analyze(arm10, task=arm10.default_task, failures=2)
print(
    f"analyze(arm10): task {rep10.task}, "
    f"worst two-failure rho {rep10.worst_case[2].relative_manipulability:.6f}"
    f" (bound {rep10.worst_case[2].bound:.6f})"
)

# %%
fig, ax = plt.subplots(figsize=(6, 5))
M = np.full((10, 10), np.nan)
for (i, j), val in zip(ix.failure_sets(10, 2), rho10, strict=True):
    M[i, j] = M[j, i] = val
im = ax.imshow(M, vmin=0.40, vmax=0.50, cmap="viridis")
fig.colorbar(im, label=r"$\rho_{ij}$ measured on the URDF [1]")
ax.set_xticks(range(10), [str(k) for k in range(1, 11)])
ax.set_yticks(range(10), [str(k) for k in range(1, 11)])
ax.set_xlabel("failed joint i")
ax.set_ylabel("failed joint j")
ax.set_title("10-joint arm: every pair of failures leaves sqrt(10/45)", fontsize=10)
plt.show()

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    scene10 = FailureScene(arm10, arm10.q_ref, locked=["joint3", "joint8"], task=d10.task)
print(scene10.summary)
scene10.show(mode="inline")

# %% [markdown]
# ## 4.5 Six task dimensions: 16 joints, 4 of them prismatic
#
# (The table above is about *Jacobians*; that a Jacobian is also an arm is a separate
# question, answered by construction for (3, 6) and (5, 10) above.) For m = 6 the Seidel
# matrix of the Clebsch graph has the two eigenvalues 5 (six times) and −3 (ten times), so
# P_N = (5I − S)/8 is a rank-10 projector with a = 10/16, |b| = 1/8, and every two-failure
# index is √(a² − b²) = √(3/8) = √(C(10, 2)/C(16, 2)) ≈ 0.6124, the bound. A chain of 16
# *revolute* joints realising it was not found (a count of equations against unknowns
# explains why it is hard: docs/theory.md §8.4, numerical evidence, not a proof), but 12
# revolute and 4 prismatic joints (along four linearly dependent frame vectors, moved to
# the base) realise it exactly. `equal_ft_design(6)` tries the revolute chain first, then
# the mixed one; one start of each keeps this cell short. Its indices hold with the
# prismatic rates in m/s: they depend on the length unit (docs/theory.md §1, Units).

# %%
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    d16 = equal_ft_design(6, restarts=1)
print(str(d16).split("\n")[0])
for note in d16.notes:
    print(" -", note[:160])
arm16, J16 = emit_and_measure(d16, "equal_ft_6x16.urdf")
kinds16 = [arm16.model.joints[arm16.model.getJointId(j)].shortname() for j in arm16.joint_names]
prismatic16 = sum(k.startswith("JointModelP") for k in kinds16)
rho16 = ix.relative_manipulabilities(J16, 2)
print(
    f"URDF in Pinocchio: {arm16.n} joints, {prismatic16} prismatic; all {rho16.size} "
    f"two-failure indices in [{rho16.min():.8f}, {rho16.max():.8f}]; "
    f"sqrt(45/120) = {math.sqrt(45 / 120):.8f}"
)

# %% [markdown]
#
# ## Summary
#
# * Equal fault tolerance to two failures forces P_N = aI + bS with a two-eigenvalue
#   Seidel matrix S: an equiangular tight frame. The dissertation's integer test (5.6)–(5.7) is a
#   necessary condition only.
# * m = 3, n = 6 (the icosahedron's diagonals) and m = 5, n = 10 (Paley's conference
#   matrix) exist and are realised as revolute arms, m = 6, n = 16 (the Clebsch graph) as
#   an arm with 4 prismatic joints; m = 2 and m = 4 have none; no arm is equally fault
#   tolerant to three or more failures.
# * ftpin's designs go through DH tables and URDF and are re-measured in Pinocchio.
#
# ### Checks

# %%
# --- the dissertation's integer test (5.6)-(5.7), computed here, agrees with ftpin's reasoning
for m in range(2, 7):
    cands, ints, _ = integer_test_5_7(m)
    summ = equal_ft_summary(m, 2)
    assert tuple(cands) == summ.candidates and tuple(ints) == summ.integer_candidates, m
a24, b24 = 4 / 6, -(1 / 6) * math.sqrt(4 * 2 / 5)  # m = 2, r = 4 in (5.3)
assert math.isclose(integer_test_5_7(2)[2][4], (1 - 2 * a24) / b24)  # (5.6) == (5.5)
assert math.isclose(integer_test_5_7(2)[2][4], math.sqrt(10) / 2)  # not the printed sqrt(5)/2
assert squares == 0  # no conference matrix of order 4
assert [n for n in range(4, 21) if status.get((2, n)) == "exists"] == []
assert [n for n in range(6, 21) if status.get((4, n)) == "exists"] == []
assert status[(3, 6)] == "exists" and status[(5, 10)] == "exists"
# --- (5.8): rho_i = 1/sqrt 2, rho_ij = 1/sqrt 5 = sqrt(C(3,2)/C(6,2)); equiangular rows
assert np.allclose(rho1, 1 / math.sqrt(2)) and np.allclose(rho2, 1 / r5)
assert math.isclose(ix.worst_case_bound(6, 3, 2), 1 / r5)
G = N58 @ N58.T / 0.5
assert np.allclose(np.abs(G[~np.eye(6, dtype=bool)]), 1 / r5)
# --- Table 5.1 from (5.10): |alpha| to 0.1 deg (the dissertation prints 1 decimal), a to 1e-3
assert np.allclose(np.abs(np.degrees(syn510.table.alpha)), np.abs(table51["alpha"]), atol=0.06)
assert np.allclose(syn510.table.a, table51["a"], atol=1e-3)
assert syn510.max_projection < 1e-4
# --- the emitted 3 x 6 URDFs, measured in Pinocchio: 1/sqrt 2 and 1/sqrt 5 to 1e-6
for kind in ("position", "orientation"):
    assert np.allclose(ix.relative_manipulabilities(jacs[kind], 1), 1 / math.sqrt(2), atol=1e-6)
    assert np.allclose(ix.relative_manipulabilities(jacs[kind], 2), 1 / r5, atol=1e-6)
# --- irrationality: 1/sqrt 2 + k/sqrt 10 = 0 has no integer solution (k = -sqrt 5)
assert all(abs(1 / math.sqrt(2) + k / math.sqrt(10)) > 1e-3 for k in range(-10, 11))
# --- the 10-joint design: Paley S^2 = 9 I, and all 45 two-failure indices sqrt(10/45) on the URDF
assert np.allclose(S10 @ S10, 9 * np.eye(10))
assert rho10.shape == (45,) and np.allclose(rho10, math.sqrt(10 / 45), atol=1e-6)
assert math.isclose(math.sqrt(10 / 45), 0.4714, abs_tol=5e-5)
assert d10.task.rows == ("vx", "vy", "vz", "wx", "wy")
assert rep10.task_rows == d10.task.rows
assert math.isclose(rep10.worst_case[2].relative_manipulability, math.sqrt(10 / 45), abs_tol=1e-6)
# --- the (6, 16) design: 12 revolute + 4 prismatic joints, all 120 indices sqrt(45/120)
assert status[(6, 16)] == "exists"
assert arm16.n == 16 and prismatic16 == 4 and d16.task.rows == ("vx", "vy", "vz", "wx", "wy", "wz")
assert rho16.shape == (120,) and np.allclose(rho16, math.sqrt(45 / 120), atol=1e-6)
# --- the views are self-contained pages naming the locked joints
for scene, locked in ((scene3, ("joint2", "joint5")), (scene10, ("joint3", "joint8"))):
    assert scene.locked == locked and "<script src=" not in scene.to_html()
print("notebook 4: all checks passed")

# %% [markdown]
# ## Exercises
#
# Solutions in the collapsed cell below, each checked against a closed form.
#
# 1. **One failure of the 16-joint arm.** Equal fault tolerance to two failures implies it
#    for one (Theorem 4). Predict every ρᵢ of the (6, 16) design from pᵢᵢ = r/n, then read
#    them off the URDF of §4.5.
# 2. **The icosahedron's Seidel matrix.** From the null space (5.8) of §4.2, form
#    S = (P_N − aI)/|b| with a = 1/2, |b| = 1/(2√5). Show that S is a symmetric ±1 matrix
#    with zero diagonal and S² = 5I: a conference matrix of order 6.
# 3. **The Clebsch numbers.** Compute the eigenvalues of the Seidel matrix of the Clebsch
#    graph, S = 𝟙𝟙ᵀ − I − 2A with A = `ftpin.design.clebsch_graph()` (ftpin's
#    `seidel_matrix(6, 16)`), and, from P_N = (5I − S)/8, the two-failure index √(a² − b²).
#    Which bound does it attain?

# %% [markdown]
# ### Solutions

# %% tags=["hide-cell"] jupyter={"source_hidden": true, "outputs_hidden": true}
# 1. p_ii = r/n = 10/16, so every rho_i = sqrt(10/16) = 0.7906
rho16_1 = ix.relative_manipulabilities(J16, 1)
print("rho_i on the URDF:", np.unique(np.round(rho16_1, 8)), " sqrt(10/16) =", math.sqrt(10 / 16))
assert np.allclose(rho16_1, math.sqrt(10 / 16), atol=1e-6)
assert math.isclose(ix.worst_case_bound(16, 6, 1), math.sqrt(10 / 16), rel_tol=1e-12)

# 2. S = (P - I/2) 2 sqrt(5): +-1 off the diagonal, 0 on it, S^2 = (n - 1) I = 5 I
S6 = (N58 @ N58.T - np.eye(6) / 2) * 2 * r5
print("S =\n", np.round(S6, 12))
assert np.allclose(np.abs(S6[~np.eye(6, dtype=bool)]), 1.0) and np.allclose(np.diag(S6), 0.0)
assert np.allclose(S6, S6.T) and np.allclose(S6 @ S6, 5 * np.eye(6))

# 3. eigenvalues 5 (x6) and -3 (x10); a = 10/16, |b| = 1/8: sqrt(a^2 - b^2) = sqrt(3/8)
A16 = clebsch_graph()
S16 = (np.ones((16, 16)) - np.eye(16) - 2 * A16).astype(float)
eig = np.sort(np.linalg.eigvalsh(S16))
assert np.allclose(eig, np.sort(np.linalg.eigvalsh(seidel_matrix(6, 16).astype(float))))
a16, b16 = 10 / 16, 1 / 8
print("eigenvalues:", np.round(eig, 10), " rho_ij =", math.sqrt(a16**2 - b16**2))
assert np.allclose(eig[:10], -3.0) and np.allclose(eig[10:], 5.0)
P16 = (5 * np.eye(16) - S16) / 8
assert np.allclose(P16 @ P16, P16) and round(np.trace(P16)) == 10
assert math.isclose(math.sqrt(a16**2 - b16**2), ix.worst_case_bound(16, 6, 2), rel_tol=1e-12)
tmp.cleanup()
