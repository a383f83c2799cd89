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
# # 3 · Any URDF: which joints are critical, where, and how often
#
# Notebooks 1 and 2 used a textbook arm. Here the same questions are asked of real arms
# shipped by `example-robot-data`: the 7-joint Franka **Panda** and the 6-joint **UR5**.
# You will learn to
#
# 1. load an arm from a URDF and check that the Jacobian ftpin uses is the right one;
# 2. read a fault-tolerance report: which locked or free-swinging joint is fatal at a
#    posture, and *why* (the null space, again);
# 3. see that fault tolerance depends on the **task** (a UR5 is not redundant for the full
#    pose, but has r = 3 for positioning);
# 4. collect **statistics over the joint range**: how often is each joint the worst to lose,
#    how far the arm is from the optimum (4.37);
# 5. look at the worst failure in a **MeshCat** view embedded in the page.
#
# Reading time about 15 minutes. Every index is the one of notebooks 1 and 2: ρ_S (4.4),
# (4.34); the worst case and its bound (4.37); the physical locked-joint index
# w(J_A (H_AA)⁻¹) (docs/theory.md §3) and the free-swinging index (4.19).

# %%
import math
import warnings

import matplotlib.pyplot as plt
import numpy as np

import ftpin
from ftpin import indices as ix
from ftpin.analysis import configuration_map
from ftpin.viz import FailureScene

np.set_printoptions(precision=4, suppress=True)
print("example-robot-data arms known to ftpin:", ", ".join(ftpin.EXAMPLE_ROBOTS))

# %% [markdown]
# ## 3.1 The Panda and its Jacobian
#
# `Arm.from_example("panda")` reads the URDF and SRDF of example-robot-data. The arm is the
# chain from the root to the tool frame (the SRDF end effector, `panda_hand_tcp`); the two
# finger joints are held at their reference values, so n = 7. The reference posture is
# the SRDF's `default` group state. For any URDF file use
# `ftpin.Arm.from_urdf(path, tip="my_tool_frame")`.
#
# The spatial Jacobian has rows (vx, vy, vz, wx, wy, wz) in world axes with the tool point
# as origin (Pinocchio `LOCAL_WORLD_ALIGNED`, docs/theory.md §1). Never trust a Jacobian you
# have not checked: its linear rows must be the derivative of the tool position, which central
# differences of Pinocchio's forward kinematics give independently.

# %%
panda = ftpin.Arm.from_example("panda")
print(panda, "| tool:", panda.tip, "| reference:", panda.reference_source)
print("joints:", panda.joint_names)
q0 = np.array(panda.q_ref)
J0 = panda.jacobian(q0, "spatial")

h = 1e-6
fd = np.column_stack(
    [
        (panda.tip_placement(q0 + h * e).translation - panda.tip_placement(q0 - h * e).translation)
        / (2 * h)
        for e in np.eye(panda.n)
    ]
)
print("max |J_linear - finite differences| =", np.abs(J0[:3] - fd).max())

# %% [markdown]
# ## 3.2 Reading the report
#
# `ftpin.analyze(arm, q, task=..., failures=f)` evaluates every locked set of size 1..f and
# every free-swinging set of size 1..f. A 7-joint arm doing a 6-dimensional task has
# r = 1: any *two* locked joints leave 5 columns for 6 task directions, so every ρ_S with
# |S| = 2 is 0 (f > r). The interesting column is f = 1.

# %%
rep = ftpin.analyze(panda, q0, task="spatial", failures=2)
print(rep)
nhat = ix.null_space(J0)[:, 0]
print("unit null vector n^ =", nhat, "  -> rho_i = |n^_i| (4.30)")

# %% [markdown]
# At the reference posture joints 2, 4 and 6 are **fault-intolerant** when locked: the
# unit null vector (the direction of self-motion) has zero components there. With joints
# 1, 3 and 5 at zero the arm lies in a vertical plane; the odd joints' axes lie in that
# plane and the even joints' axes are perpendicular to it, and the only self-motion turns
# joints 1, 3, 5, 7. So none of joints 2, 4, 6 takes part in it, and losing any of them
# loses a task direction. A rank test of the reduced Jacobian (a different algorithm,
# SVD) agrees.
#
# The dynamic columns tell a second story: with **joint 7 free-swinging**, d = 0. A
# passive joint transmits every force and moment except the moment about its own axis,
# so the last body's inertial moment about that axis must vanish: a linear constraint on
# the last body's acceleration that no torque of the other joints can lift. One task
# direction of acceleration is lost, at every posture. A free joint 6 is nearly as bad.
# `report.failure(...)` picks one scenario:

# %%
for i, name in enumerate(panda.joint_names):
    rank_i = np.linalg.matrix_rank(np.delete(J0, i, 1), tol=1e-9)
    rho_i = rep.failure(locked=[name]).relative_manipulability
    print(f"{name:13s} rank(J without column) = {rank_i}   rho = {rho_i:.4f}")
print(rep.failure(free=["panda_joint7"]))

# %% [markdown]
# The locked-arm model is a second, independent route to the same numbers: `arm.locked`
# builds the arm with the joint removed by `pinocchio.buildReducedModel`, whose
# Jacobian and inertia are computed by Pinocchio from scratch. Its Jacobian is J with one
# column removed, and its CRBA inertia is H_AA, the matrix of the physical locked-joint
# index w(J_A (H_AA)⁻¹) (docs/theory.md §3).

# %%
H0 = panda.inertia(q0)
lock = panda.locked(["panda_joint5"], q0)
J_red, H_red = lock.jacobian(lock.q_ref, "spatial"), lock.inertia(lock.q_ref)
keep = [i for i in range(7) if i != 4]
print("reduced Jacobian == J without column 5:", np.allclose(J_red, J0[:, keep], atol=1e-12))
print("reduced CRBA == H_AA:", np.allclose(H_red, H0[np.ix_(keep, keep)], atol=1e-9))
d_red = ix.dynamic_manipulability(J_red, H_red)
print("w(J_A H_red^-1) =", d_red, " report:", rep.failure(locked=["panda_joint5"]).dynamic_locked)

# %% [markdown]
# ## 3.3 Over the joint range: statistics
#
# One posture proves little; a designer wants to know how the arm behaves over its
# whole joint range. We draw 20 000 configurations uniformly within the joint limits and
# hand the whole batch to the same `ftpin.analyze`: it fills the Jacobians and inertias
# from Pinocchio in one loop and computes every index batched, returning a report whose
# fields have a leading axis of length N. `batch.statistics()` summarises it (the CLI's
# `ftpin analyze panda --samples 20000` prints the same table).

# %%
Q = panda.sample(20_000, seed=0)
batch = ftpin.analyze(panda, Q, task="spatial", failures=1)
assert batch.shape == (len(Q),)  # a batch of configurations: a report of shape (N,)
print(batch.statistics())
wc = batch.worst_case[1]
rho = wc.all_values  # (20000, 7): rho_i per sample
ok = ~np.isnan(wc.relative_manipulability)
names = panda.joint_names
d_free = np.stack([np.asarray(batch.failure(free=[j]).dynamic_free) for j in names], axis=-1)
d_lock = np.stack([np.asarray(batch.failure(locked=[j]).dynamic_locked) for j in names], axis=-1)
worst_counts = np.bincount(wc.joint_indices[ok, 0], minlength=7)
print("worst joint to lose, share of samples:", np.round(worst_counts / ok.sum(), 3))
median_worst = float(np.median(wc.relative_manipulability[ok]))
share = median_worst / wc.bound
print(f"median worst single-failure rho {median_worst:.4f} = {share:.1%} of the bound")
free_over_locked = np.median(d_free / d_lock, axis=0)  # per joint, over the samples
print("median of d_free / d_locked per joint:", np.round(free_over_locked, 4))

# %%
labels = [f"j{i + 1}" for i in range(7)]
fig, axes = plt.subplots(1, 3, figsize=(16, 4.2))
axes[0].boxplot([rho[ok, i] for i in range(7)], showfliers=False)
axes[0].set_xticks(range(1, 8), labels)
axes[0].axhline(wc.bound, color="tab:red", ls="--", label="optimum 1/sqrt(7) (4.37)")
axes[0].set_title("rho_i when joint i locks, over the joint range", fontsize=10)
axes[0].set_xlabel("locked joint i")
axes[0].set_ylabel(r"$\rho_i$ [1]")
axes[0].legend(fontsize=8)
axes[1].bar(labels, worst_counts / ok.sum(), color="tab:orange")
axes[1].set_title("how often joint i is the worst one to lose", fontsize=10)
axes[1].set_xlabel("joint i")
axes[1].set_ylabel("share of the samples [1]")
axes[2].hist(wc.relative_manipulability[ok], bins=60, color="tab:blue")
axes[2].axvline(wc.bound, color="tab:red", ls="--")
axes[2].set_yscale("log")
axes[2].set_title("worst single-failure rho over the samples", fontsize=10)
axes[2].set_xlabel(r"$\min_i \rho_i$ [1]")
axes[2].set_ylabel("samples")
plt.tight_layout()
plt.show()

fig, ax = plt.subplots(figsize=(8, 3.8))
pos = np.arange(7)
ax.bar(pos - 0.2, np.median(d_lock, 0), 0.4, label="locked (physical)")
ax.bar(pos + 0.2, np.median(d_free, 0) + 1e-3, 0.4, label="free-swinging (+1e-3, for the log axis)")
ax.set_yscale("log")
ax.set_xticks(pos, labels)
ax.set_xlabel("failed joint")
ax.set_ylabel(r"median $d$ [1/(kg$^6$ m$^9$)]")
ax.legend()
ax.set_title(
    "Panda: locked vs free-swinging single failures (median over the samples)", fontsize=10
)
plt.show()

# %% [markdown]
# The Panda is far from optimally fault tolerant: the median of its worst single-failure
# ρ is about 0.03, under a tenth of the bound 1/√7 ≈ 0.378, and joint 4 (the elbow) is the
# worst one to lose in most of the workspace (about two samples in three). The geometry
# says why: the axes of joints 1–3 nearly meet at the shoulder and those of 5–7 nearly at
# the wrist, so the elbow is almost the only joint that changes the shoulder–wrist
# distance; the small link offsets of the Panda are all that keep ρ₄ above zero. A
# free-swinging failure is much worse than a locked one for the wrist joints (the median
# ratio of the two indices is below a quarter for joints 5–7, about 1 for joints 1–2),
# and a free joint 7 is always fatal. (The d of the task `spatial` has the unit
# 1/(kg⁶·m⁹), docs/theory.md §1.)
#
# ## 3.4 A map over two joints
#
# The dissertation's Figures 6.3/6.4 are maps over two joints with the others fixed; the same
# view of the Panda, over joints 4 and 6. Not at the reference posture: there joints 3 and
# 5 are at zero, which keeps joint 2 fault-intolerant whatever joints 4 and 6 do (try it:
# the map is identically 0). We fix the other joints at a *typical* sampled posture, the
# one whose worst case is the median of the samples (the white star).

# %%
k_view = int(np.argsort(wc.relative_manipulability)[len(Q) // 2])
q_view = Q[k_view]  # a typical posture: median worst case
pmaps = {
    idx: configuration_map(
        panda,
        idx,
        ["panda_joint4", "panda_joint6"],
        grid=81,
        q=q_view,
        task="spatial",
        progress=False,
    )
    for idx in ["min_relative"] + [f"relative:{j}" for j in panda.joint_names]
}
g4, g6 = pmaps["min_relative"].x, pmaps["min_relative"].y
Z = pmaps["min_relative"].values
rho_grid = np.stack([pmaps[f"relative:{j}"].values for j in panda.joint_names])
worst_grid = np.argmin(rho_grid, axis=0)

fig, axes = plt.subplots(1, 2, figsize=(13, 4.5))
cs = axes[0].contourf(np.degrees(g4), np.degrees(g6), Z, levels=20, cmap="viridis")
fig.colorbar(cs, ax=axes[0], label=r"$\min_i \rho_i$ [1]")
cs = axes[1].contourf(
    np.degrees(g4), np.degrees(g6), worst_grid + 1, levels=np.arange(0.5, 8.5), cmap="tab10"
)
fig.colorbar(cs, ax=axes[1], ticks=range(1, 8), label="worst joint")
for ax in axes:
    ax.plot(np.degrees(q_view[3]), np.degrees(q_view[5]), "w*", ms=14)
    ax.set_xlabel("panda_joint4 [deg]")
    ax.set_ylabel("panda_joint6 [deg]")
axes[0].set_title("Panda: worst single-failure rho (others at q_view)", fontsize=10)
axes[1].set_title("which locked joint is the worst", fontsize=10)
plt.show()

# %% [markdown]
# ## 3.5 The task decides: a UR5 positioning a point
#
# A 6-joint UR5 has r = 0 for the full pose: every locked joint is fatal. Asked only to
# *position* its tool point (task `position`, m = 3), it has r = 3 and can survive up to
# three locked joints. Two things to notice in its report:
#
# * `wrist_3_joint` has ρ = 1: the tool frame `tool0` lies on its axis, so that joint
#   never moved the task point; losing it costs nothing;
# * the identity (4.36) fixes the sum Σ_{|S| = 2} ρ_S² = C(3, 2) = 3, and the bound for
#   two failures is √(C(3, 2)/C(6, 2)) = 1/√5 ≈ 0.447 (compare notebook 4, where an arm
#   reaching it at its design posture is built).

# %%
ur5 = ftpin.Arm.from_example("ur5")
rep5 = ftpin.analyze(ur5, task="position", failures=3)
print(rep5)
batch5 = ftpin.analyze(ur5, ur5.sample(20_000, seed=1), task="position", failures=3, dynamics=False)
assert batch5.shape == (20_000,)
wc5 = batch5.worst_case
fig, ax = plt.subplots(figsize=(8, 3.8))
for f, w in wc5.items():
    v = w.relative_manipulability[~np.isnan(w.relative_manipulability)]
    ax.hist(v, bins=60, histtype="step", lw=2, label=f"f = {f}: bound {w.bound:.3f}")
ax.set_yscale("log")
ax.set_xlabel(r"worst-case $\rho_S$ over the samples [1]")
ax.set_ylabel("samples")
ax.legend()
ax.set_title("UR5, position task: worst f-joint locked failure", fontsize=10)
plt.show()

# %% [markdown]
# ## 3.6 Look at it: the worst failure in MeshCat
#
# `ftpin.viz.FailureScene` draws the arm at q from its URDF meshes, marks locked joints
# (red, with a padlock) and free-swinging ones (amber), overlays the manipulability
# ellipsoid at the tool before (blue) and after (purple) the failure, and, when some
# redundancy is left after the failure, animates the self-motion still possible with the
# tool held still (the Panda has none left: r − f = 0). `worst_failure` picks the set with
# the smallest ρ; we show it at the typical posture `q_view` of §3.4. The view is a
# self-contained static HTML page (no server needed: drag to rotate, scroll to zoom);
# `scene.save_html("panda.html")` writes the same page to a file, and `scene.show()`
# outside Jupyter serves it live on 127.0.0.1.

# %%
with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # DAE meshes cannot be recoloured
    scene = FailureScene.worst_failure(panda, q_view, 1, task="spatial")
print(scene.summary)
html = scene.to_html()
scene.show(mode="inline")

# %% [markdown]
# ## Summary
#
# * A report per posture says which locked or free joint is fatal; the null space says
#   why. At the Panda's reference posture joints 2, 4, 6 cannot be lost; a free joint 7 is
#   fatal everywhere.
# * The reduced Pinocchio model (`arm.locked`) reproduces the reduced Jacobian and H_AA.
# * Statistics over the joint range show how far an arm is from the optimum of (4.37);
#   the Panda's median worst case is under a tenth of it.
# * The task matters: a UR5 is redundant (r = 3) for positioning.
#
# ### Checks

# %%
# --- the Jacobian is the derivative of the tool position (finite differences)
assert np.abs(J0[:3] - fd).max() < 1e-6
# --- reference posture: joints 2, 4, 6 fault-intolerant, confirmed by an SVD rank test
intolerant = [j for j in panda.joint_names if rep.failure(locked=[j]).fault_intolerant]
assert intolerant == ["panda_joint2", "panda_joint4", "panda_joint6"]
ranks = [np.linalg.matrix_rank(np.delete(J0, i, 1), tol=1e-9) for i in range(7)]
assert ranks == [6, 5, 6, 5, 6, 5, 6]
# --- a free joint 7 is fatal at the reference posture and a free joint 6 nearly so
assert rep.failure(free=["panda_joint7"]).dynamic_free == 0.0
d6 = rep.failure(free=["panda_joint6"]).dynamic_free
d = rep.dynamic_manipulability
assert d6 is not None and d is not None and 0.0 < d6 < 1e-3 * d
# --- rho = w(J_S) / w(J) by determinants (4.4), from fresh Pinocchio Jacobians, agrees with
#     the batch
k = np.arange(0, len(Q), 997)
Jk = panda.jacobian(Q[k], "spatial")
assert np.allclose(Jk, batch.jacobian[k], atol=1e-12)
wJ = np.sqrt(np.linalg.det(Jk @ np.swapaxes(Jk, -1, -2)))
for i in range(7):
    Ji = np.delete(Jk, i, axis=2)
    assert np.allclose(
        np.sqrt(np.abs(np.linalg.det(Ji @ np.swapaxes(Ji, -1, -2)))) / wJ, rho[k, i], atol=1e-6
    )
# --- identity (4.36) and bound (4.37) on every sample
assert np.allclose(np.sum(rho[ok] ** 2, axis=-1), 1.0, atol=1e-9)
assert math.isclose(wc.bound, 1 / math.sqrt(7))
assert np.all(wc.relative_manipulability[ok] <= wc.bound + 1e-12)
# --- the prose of 3.3: joint 4 the worst in most samples, the median worst case under a
#     tenth of the bound, a free wrist joint much worse than a locked one
assert int(np.argmax(worst_counts)) == 3 and worst_counts[3] / ok.sum() > 0.5
assert median_worst < 0.1 * wc.bound
assert np.all(free_over_locked[4:] < 0.25) and np.all(np.abs(free_over_locked[:2] - 1) < 0.2)
# --- 3.4: at the reference posture the map over joints 4 and 6 is identically 0 (joint 2)
at_ref = configuration_map(
    panda,
    "min_relative",
    ["panda_joint4", "panda_joint6"],
    grid=9,
    q=q0,
    task="spatial",
    progress=False,
)
assert np.all(at_ref.values[~np.isnan(at_ref.values)] == 0.0)
# --- the map: min over the per-joint maps; a 3 x 3 map centred on q_view agrees with the
#     batch there
assert np.allclose(rho_grid.min(axis=0), Z, atol=1e-12)
tiny = configuration_map(
    panda,
    "min_relative",
    ["panda_joint4", "panda_joint6"],
    grid=3,
    q=q_view,
    x_range=(q_view[3] - 0.1, q_view[3] + 0.1),
    y_range=(q_view[5] - 0.1, q_view[5] + 0.1),
    task="spatial",
    progress=False,
)
assert math.isclose(
    tiny.values[1, 1], wc.relative_manipulability[k_view], rel_tol=1e-9, abs_tol=1e-12
)
assert np.all(rep.worst_case[2].relative_manipulability == 0.0) and rep.worst_case[2].bound == 0.0
# --- reduced Pinocchio model == J without the column, and H_AA; the physical locked index
assert np.allclose(J_red, J0[:, keep], atol=1e-12) and np.allclose(
    H_red, H0[np.ix_(keep, keep)], atol=1e-9
)
d_locked5 = rep.failure(locked=["panda_joint5"]).dynamic_locked
assert d_locked5 is not None and math.isclose(d_red, d_locked5, rel_tol=1e-9)
# --- a free last joint is fatal for the spatial task at every sample
assert np.all(d_free[:, 6] == 0.0) and np.all(d_lock[ok, 6] > 0.0)
# --- UR5, position task: rho = 1 for the joint whose axis holds the tool point; (4.36), (4.37)
rho_w3 = rep5.failure(locked=["wrist_3_joint"]).relative_manipulability
assert rho_w3 is not None and math.isclose(rho_w3, 1.0, rel_tol=1e-9)
ok5 = ~batch5.singular
for f in (1, 2, 3):  # (4.36): sum = C(3, f)
    assert np.allclose(np.sum(wc5[f].all_values[ok5] ** 2, -1), math.comb(3, f), atol=1e-8)
    assert np.all(wc5[f].relative_manipulability[ok5] <= wc5[f].bound + 1e-12)
assert math.isclose(wc5[2].bound, 1 / math.sqrt(5)) and math.isclose(
    wc5[3].bound, math.sqrt(1 / 20)
)
# --- the view: self-contained HTML of the worst failure at q_view
worst_name = panda.joint_names[int(wc.joint_indices[k_view, 0])]
assert scene.locked == (worst_name,)
assert "<script src=" not in html and len(html) > 10_000
print("notebook 3: all checks passed")

# %% [markdown]
# ## Exercises
#
# Solutions in the collapsed cell below, each checked by a second computation.
#
# 1. **The UR5 and the full pose.** Which single locked joints of the UR5 are fatal for the
#    task `spatial` at its reference posture? Say why before you compute it, then confirm
#    with the rank of J without each column.
# 2. **The Panda positioning a point.** With the task `position` (m = 3) the Panda has
#    r = 4. What is the bound (4.37) for two locked joints, and what is Σ_{|S|=2} ρ_S² at the
#    reference posture? Compute every ρ_S a second way, from determinants (4.4).
# 3. **Free joint 7, position only.** Is a free-swinging joint 7 still fatal when only the
#    tool point's position matters? Compute d^u₇ with `ftpin.analyze` and directly from
#    (4.19), w((J H⁻¹)[:, A]).

# %% [markdown]
# ### Solutions

# %% tags=["hide-cell"] jupyter={"source_hidden": true, "outputs_hidden": true}
# 1. r = 6 - 6 = 0: no redundancy, so every locked joint loses a task direction
rep5_pose = ftpin.analyze(ur5, task="spatial", failures=1)
J5 = ur5.jacobian(ur5.q_ref, "spatial")
fatal = [j for j in ur5.joint_names if rep5_pose.failure(locked=[j]).fault_intolerant]
print("fatal locked joints, task spatial:", fatal)
assert fatal == list(ur5.joint_names)
assert all(np.linalg.matrix_rank(np.delete(J5, i, 1), tol=1e-9) == 5 for i in range(6))

# 2. bound sqrt(C(4, 2) / C(7, 2)) = sqrt(6/21); the 21 rho_S^2 sum to C(4, 2) = 6
Jp = panda.jacobian(q0, "position")
rho_pairs = ix.relative_manipulabilities(Jp, 2)
w_p = math.sqrt(np.linalg.det(Jp @ Jp.T))
by_det = [
    math.sqrt(max(np.linalg.det(np.delete(Jp, S, 1) @ np.delete(Jp, S, 1).T), 0.0)) / w_p
    for S in ix.failure_sets(7, 2)
]
print("bound:", ix.worst_case_bound(7, 3, 2), " sum rho_S^2:", np.sum(rho_pairs**2))
assert math.isclose(ix.worst_case_bound(7, 3, 2), math.sqrt(6 / 21), rel_tol=1e-12)
assert np.allclose(rho_pairs, by_det, atol=1e-6)  # ftpin reports rho <= 1e-6 as exactly 0
assert math.isclose(float(np.sum(rho_pairs**2)), 6.0, rel_tol=1e-9)

# 3. not fatal: w of the six active columns of J H^-1 (3 x 6) is positive
d7 = ftpin.analyze(panda, task="position", failures=1).failure(free=["panda_joint7"]).dynamic_free
M7 = (Jp @ np.linalg.inv(panda.inertia(q0)))[:, :6]
print("d^u_7, position task:", d7, " w((J H^-1)[:, A]) =", math.sqrt(np.linalg.det(M7 @ M7.T)))
assert d7 is not None and d7 > 0.0
assert math.isclose(d7, math.sqrt(np.linalg.det(M7 @ M7.T)), rel_tol=1e-6)
