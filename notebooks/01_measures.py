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
# # 1 · Measuring fault tolerance: manipulability, relative manipulability, worst case
#
# A robot arm working where nobody can repair it (a reactor, orbit, the deep sea) must
# keep doing its job when a joint fails. A common failure is a **locked joint**: the
# motor or its sensor fails and the brake holds the joint still. This notebook
# teaches the *local* measures that say how much of the arm's dexterity survives such a
# failure, on the example the dissertation uses throughout its chapter 6: a planar
# arm with three revolute joints and unit links, tracking the tool's position (vx, vy).
#
# You will learn
#
# 1. the manipulability *w* (4.1) and why a locked joint deletes a Jacobian column (4.3);
# 2. the relative manipulability index ρ (4.4), its null-space form (4.30), (4.33), (4.34);
# 3. the identity (4.36) and the worst-case bound (4.37) that make *optimal* fault
#    tolerance a well-posed design target;
# 4. the configuration-space maps of the dissertation's Figures 6.3, 6.4 and 6.10–6.13;
# 5. why the condition number and *w* are poor fault-tolerance measures (§6.4.4) and
#    ρ is not (units and frames).
#
# Equation numbers are those of the dissertation (chapters 4 and 6); `docs/theory.md` in
# the repository summarises the math, with ftpin's corrections to the dissertation.
# Everything below is computed by ftpin from Pinocchio, a checks cell asserts the numbers the
# text teaches against closed forms, and three exercises with hidden solutions end it.

# %%
import math

import matplotlib.pyplot as plt
import numpy as np
from planar import draw_arm, draw_theta23_surface, ellipse, planar_urdf, theta23_map

import ftpin
from ftpin import indices as ix

np.set_printoptions(precision=4, suppress=True)


# %% [markdown]
# ## 1.1 The arm
#
# Links of length l₁ = l₂ = l₃ = 1 m along x, joints about z. The tool position (6.8) is
#
# x = l₁c₁ + l₂c₁₂ + l₃c₁₂₃,  y = l₁s₁ + l₂s₁₂ + l₃s₁₂₃  (c₁₂ = cos(θ₁+θ₂), …)
#
# so the 2 × 3 Jacobian is (6.10)
#
# $$
# J = \begin{bmatrix}
#   -l_1 s_1 - l_2 s_{12} - l_3 s_{123} & -l_2 s_{12} - l_3 s_{123} & -l_3 s_{123} \\
#   l_1 c_1 + l_2 c_{12} + l_3 c_{123} & l_2 c_{12} + l_3 c_{123} & l_3 c_{123}
# \end{bmatrix}.
# $$
#
# ftpin reads any URDF; `planar_urdf` (in `notebooks/planar.py`, beside the tutorials, with
# the drawing helpers `draw_arm` and `ellipse`) writes this one (the links are 10 kg uniform
# thin rods, which notebook 2 needs). The task `"vx,vy"` selects the two rows of the tool's
# linear velocity: m = 2 task dimensions, n = 3 joints, **r = n − m = 1 degree of
# redundancy**.


# %%
arm = ftpin.Arm.from_urdf(planar_urdf(), tip="tool")
print(arm, arm.joint_names)

# %% [markdown]
# At the dissertation's configuration (6.13), θ = (0°, 30°, −60°), (6.10) gives (6.14):
# J = [[0, 0, ½], [1 + √3, √3, √3/2]]. Pinocchio agrees:

# %%
q613 = np.radians([0.0, 30.0, -60.0])
J = arm.jacobian(q613, task="vx,vy")
s3 = math.sqrt(3.0)
J614 = np.array([[0.0, 0.0, 0.5], [1 + s3, s3, s3 / 2]])
print(J)
print("max |J - (6.14)| =", np.abs(J - J614).max())


# %% [markdown]
# ## 1.2 Manipulability (4.1)
#
# Yoshikawa's manipulability w(J) = √det(J Jᵀ) = σ₁σ₂⋯σₘ is the product of the singular
# values of J: up to a constant it is the area (volume) of the **manipulability ellipse**
# {J θ̇ : ‖θ̇‖ ≤ 1}, the tool velocities reachable with unit joint speed. It is 0 exactly at
# a singular configuration. For r = 1 it also equals the length of the *canonical* null
# vector whose components are signed maximal minors of J (4.25), (4.27): w(J) = ‖n_J‖.
# For the planar 3R the cross product of the two rows gives it (6.11), (6.12):
#
# n_J = (s₃, −s₃ − s₂₃, s₂ + s₂₃)  (unit links).


# %%
def n_closed_form(t2, t3):
    # (6.12): canonical null vector of the unit-link planar 3R (theta1 plays no role)
    return np.array([np.sin(t3), -np.sin(t3) - np.sin(t2 + t3), np.sin(t2) + np.sin(t2 + t3)])


nJ = n_closed_form(q613[1], q613[2])
print("n_J (6.15)           :", nJ, " J n_J =", J @ nJ)
print("w = sqrt(det J J^T)  :", ix.manipulability(J))
print("sigma_1 * sigma_2    :", np.prod(ix.singular_values(J)))
print("||n_J||  (4.27)      :", np.linalg.norm(nJ))

# %% [markdown]
# ## 1.3 A locked joint deletes a column: reduced and relative manipulability
#
# When joint i locks, θ̇ᵢ = 0 and the tool moves with ⁱJ, the Jacobian with column i
# removed. Its manipulability is the **reduced manipulability** wᵢ(J) = w(ⁱJ) (4.3); for f
# simultaneous failures delete f columns. Since wᵢ depends on units and on how dexterous
# the arm was to begin with, the dissertation uses the **relative manipulability index** (4.4)
#
# ρᵢ = wᵢ(J) / w(J) ∈ [0, 1].
#
# ρ = 0 means the failure is *fault-intolerant* at this configuration: the tool can no
# longer move in every task direction. ρ = 1 means losing the joint costs nothing: the
# others span every task direction as well as before (the joint only added self-motion).
# For r = 1 the reduced manipulabilities are the components of the canonical null vector,
# wᵢ = |nᵢ| (4.26), hence (4.30)
#
# ρᵢ = |n̂ᵢ|,  n̂ = n_J / ‖n_J‖.
#
# At (6.13), n_J ∝ (−√3/2, (1+√3)/2, 0) (6.15): the third component is zero, so **locking
# joint 3 there is fatal** (Figure 6.2). `ftpin.analyze` computes every index at once:

# %%
report = ftpin.analyze(arm, q613, task="vx,vy", failures=1)
print(report)
rho = np.array([report.failure(locked=[j]).relative_manipulability for j in arm.joint_names])
print("rho from the report :", rho)
print("|n_J| / ||n_J||     :", np.abs(nJ) / np.linalg.norm(nJ))
print(
    "w(J without column i) / w(J):",
    [ix.manipulability(np.delete(J, i, axis=1)) / ix.manipulability(J) for i in range(3)],
)

# %% [markdown]
# The picture: the arm at (6.13), its manipulability ellipse at the tool, and the
# "ellipse" left after each locked failure (the image of the unit disc under ⁱJ).
# Locking joint 3 collapses it to a segment: the tool can only move along one line.

# %%
fig, axes = plt.subplots(1, 4, figsize=(15, 4), sharex=True, sharey=True)
titles = ["no failure"] + [f"joint {i + 1} locked, rho = {rho[i]:.3f}" for i in range(3)]
for k, ax in enumerate(axes):
    failed = () if k == 0 else (k - 1,)
    P = draw_arm(ax, arm, q613, failed)
    M = J if k == 0 else np.delete(J, k - 1, axis=1)
    E = ellipse(M, P[-1], scale=0.3)
    ax.fill(E[:, 0], E[:, 1], alpha=0.3, color="tab:blue" if k == 0 else "tab:orange")
    E0 = ellipse(J, P[-1], scale=0.3)
    ax.plot(E0[:, 0], E0[:, 1], "--", color="tab:blue", lw=1)
    ax.set_title(titles[k], fontsize=10)
    ax.grid(alpha=0.3)
fig.suptitle("Planar 3R at (6.13): velocity ellipses (scaled 0.3) before and after a lock")
fig.tight_layout()
plt.show()

# %% [markdown]
# ## 1.4 ρ depends only on the null space: identity (4.36) and bound (4.37)
#
# Let N be an n × r matrix whose columns are an orthonormal basis of null(J). Then for any
# set S of locked joints (4.33), (4.34)
#
# ρ_S = w(N_S) = √det(P_N[S, S]),  P_N = N Nᵀ = I − J⁺J,
#
# where N_S holds the rows S of N: **ρ is a property of the null space alone** (ftpin
# computes it this way, from a QR null-space basis, never as a ratio of tiny
# determinants). Summing principal minors of the projector P_N gives the identity (4.36)
#
# Σ_{|S| = f} ρ_S² = C(r, f),
#
# and since a minimum is at most the mean, the **worst case is bounded** (4.37):
#
# min_{|S| = f} ρ_S ≤ √(C(r, f) / C(n, f)).
#
# For the planar 3R (r = 1, f = 1) the bound is 1/√3 ≈ 0.5774, reached exactly when the
# three null-vector components have equal magnitude, i.e. when θ₂ + θ₃ = kπ (§6.4.1).
# An arm is **optimally (equally) fault tolerant** when every ρ_S attains the bound; this
# is the design target of notebooks 4–6.

# %%
print("sum rho_i^2 at (6.13):", np.sum(rho**2), "  C(r, f) =", math.comb(1, 1))
print("bound (4.37) for n=3, m=2, f=1:", ix.worst_case_bound(3, 2, 1), "= 1/sqrt(3) =", 1 / s3)
q_opt = np.radians([0.0, 70.0, -70.0])  # theta2 + theta3 = 0
wc_opt = ix.worst_case(arm.jacobian(q_opt, "vx,vy"), 1)
print("at (0, 70, -70) deg: every rho_i =", wc_opt.all_values, " worst =", wc_opt.value)

# the projector form (4.34), by hand
N = ix.null_space(J)  # (3, 1), orthonormal
P = np.eye(3) - np.linalg.pinv(J) @ J  # I - J^+ J
print("N N^T == I - J^+ J:", np.allclose(N @ N.T, P), "  diag P_N =", np.diag(P))


# %% [markdown]
# ## 1.5 Maps over the joint space (Figures 6.3, 6.4, 6.10–6.13)
#
# By (6.12) none of these measures depends on θ₁ (rotating the whole arm about its base
# rotates J but keeps its null space and singular values), so the dissertation draws them over
# (θ₂, θ₃). `ftpin.configuration_map(arm, index, joints, ...)` evaluates any
# index on a grid over two joints with the others fixed (batched Pinocchio calls and
# batched index math); `ftpin map` does the same from the command line and saves the
# plot and the raw grid. A 121 × 121 grid over (θ₂, θ₃), θ₁ = 0 (`theta23_map` of
# `notebooks/planar.py` makes that call):


# %%
maps = {
    name: theta23_map(arm, name)
    for name in (
        "min_reduced",
        "min_relative",
        "condition_number",
        "manipulability",
        "relative:joint1",
        "relative:joint2",
        "relative:joint3",
    )
}
deg = np.degrees(maps["min_relative"].x)  # grid of theta2 (= grid of theta3)
T2, T3 = np.meshgrid(maps["min_relative"].x, maps["min_relative"].y)  # values[i, j] at (x[j], y[i])
w_map = maps["manipulability"].values  # Fig. 6.12 / 6.13
cond_map = maps["condition_number"].values  # Fig. 6.10 / 6.11
rho_min_map = maps["min_relative"].values  # Fig. 6.4
w_red_min_map = maps["min_reduced"].values  # Fig. 6.3
rho_each = np.stack([maps[f"relative:joint{k}"].values for k in (1, 2, 3)])  # (3, 121, 121)
ok = ~np.isnan(rho_min_map)
worst_joint = np.where(ok, np.nanargmin(np.where(ok, rho_each, 1.0), axis=0), -1)
print(
    "grid",
    rho_min_map.shape,
    "| singular points:",
    int((~ok).sum()),
    "|",
    maps["min_relative"].label,
)

# %%
fig, axes = plt.subplots(2, 2, figsize=(12, 10))
panels = [
    (w_red_min_map, "Fig. 6.3  reduced manipulability", r"$\min_i w_i$ [m$^2$]"),
    (rho_min_map, "Fig. 6.4  relative manipulability", r"$\min_i \rho_i$ [1]"),
    (np.log10(np.clip(cond_map, 1, 1e3)), "Fig. 6.11  condition number", r"$\log_{10} C$ [1]"),
    (w_map, "Fig. 6.13  manipulability", r"$w$ [m$^2$]"),
]
for ax, (Z, title, unit) in zip(axes.ravel(), panels, strict=True):
    cs = ax.contourf(deg, deg, Z, levels=20, cmap="viridis")
    fig.colorbar(cs, ax=ax, label=unit)
    ax.set_title(title, fontsize=10)
    ax.set_xlabel(r"$\theta_2$ [deg]")
    ax.set_ylabel(r"$\theta_3$ [deg]")
axes[1, 0].set_title("Fig. 6.11  condition number (clipped at 1e3)", fontsize=10)
ax = axes[0, 1]
for k in (-1, 0, 1):  # theta2 + theta3 = k pi
    ax.plot(deg, -deg + 180 * k, "w--", lw=1)
ax.set_xlim(-180, 180)
ax.set_ylim(-180, 180)
plt.tight_layout()
plt.show()

# %% [markdown]
# Read the maps:
#
# * **Fig. 6.4** (min ρ) is brightest, 1/√3, on the dashed lines θ₂ + θ₃ = kπ: the optimally
#   fault-tolerant postures. It is zero on the lines where a component of (6.12) vanishes:
#   θ₃ = 0 or ±180° (ρ₁ = 0: losing joint 1 is fatal there), θ₃ + θ₂/2 = kπ or θ₂ = ±180°
#   (ρ₂ = 0: losing joint 2 is fatal) and θ₂ + θ₃/2 = kπ or θ₃ = ±180° (ρ₃ = 0: joint 3),
#   from n₂ = −2 sin(θ₃ + θ₂/2) cos(θ₂/2) and n₃ = 2 sin(θ₂ + θ₃/2) cos(θ₃/2). Where two
#   of these lines cross, e.g. at θ₂ = θ₃ = 0 (arm stretched), J is singular and ρ
#   undefined.
# * **Fig. 6.3** (min wᵢ) has the same zero set but mixes in the overall dexterity w.
# * **Figs. 6.11 / 6.13**: the condition number blows up and w vanishes only at the nine
#   grid points with θ₂, θ₃ ∈ {0, ±180°} (links stretched or folded: four postures, the
#   ±180° edges of the grid being the same angle); neither says anything about *which*
#   joint's failure hurts.
#
# The surface view of the dissertation's mesh plots (Figs. 6.10 and 6.12):

# %%
fig = plt.figure(figsize=(12, 4.5))
surfaces = [
    (np.clip(cond_map, 1, 30), "Fig. 6.10  condition number (clipped at 30)", r"$C$ [1]"),
    (w_map, "Fig. 6.12  manipulability", r"$w$ [m$^2$]"),
]
for k, (Z, title, unit) in enumerate(surfaces):
    draw_theta23_surface(fig.add_subplot(1, 2, k + 1, projection="3d"), T2, T3, Z, title, unit)
plt.show()

fig, ax = plt.subplots(figsize=(5.5, 4.5))
cs = ax.contourf(
    deg,
    deg,
    worst_joint + 1,
    levels=[-0.5, 0.5, 1.5, 2.5, 3.5],
    colors=["w", "tab:blue", "tab:orange", "tab:green"],
)
cb = fig.colorbar(cs, ticks=[1, 2, 3])
cb.set_label("worst joint to lose")
ax.set_title(r"Which locked joint is the worst, over $(\theta_2, \theta_3)$", fontsize=10)
ax.set_xlabel(r"$\theta_2$ [deg]")
ax.set_ylabel(r"$\theta_3$ [deg]")
plt.show()

# %% [markdown]
# ## 1.6 Why not the condition number? Why not w? (§6.4.4, §6.5)
#
# The condition number C(J) = σ_max/σ_min (6.7) is a fine *dexterity* measure (C = 1 is
# isotropic), but it can **improve** after a failure. The dissertation's example:
# J = [[1, 0, 1], [0, 1, 1]] has C = √3; lock joint 3 and ³J = I has C = 1, the best
# possible, although the arm lost a joint and w dropped from √3 to 1 (ρ₃ = 1/√3).

# %%
Jc = np.array([[1.0, 0.0, 1.0], [0.0, 1.0, 1.0]])
print(
    "C(J) =", ix.condition_number(Jc), "  C(J without column 3) =", ix.condition_number(Jc[:, :2])
)
print(
    "w(J) =",
    ix.manipulability(Jc),
    "  w_3 =",
    ix.reduced_manipulability(Jc, 2),
    "  rho_3 =",
    ix.relative_manipulability(Jc, 2),
)

# %% [markdown]
# w, σ_min and C also depend on **units**: write the link lengths in millimetres and the
# linear rows of J grow by 1000 while an angular row would not. ρ is a ratio of two
# manipulabilities of the *same* arm, a function of null(J) only, so it is unit- and
# frame-free (§6.5): left-multiplying J by any invertible matrix (a change of units, of
# task frame, or a mix of both) leaves null(J), hence every ρ, unchanged. A four-joint
# planar arm tracking position *and* orientation (vx, vy, wz; r = 1) shows it:

# %%
q4 = np.radians([10.0, 40.0, -70.0, 50.0])
rows = []
for unit, scale in (("m", 1.0), ("mm", 1000.0)):
    arm4 = ftpin.Arm.from_urdf(planar_urdf(lengths=(scale,) * 4), tip="tool")
    J4 = arm4.jacobian(q4, task="vx,vy,wz")
    rows.append(
        (unit, ix.manipulability(J4), ix.condition_number(J4), ix.relative_manipulabilities(J4, 1))
    )
    w4, C4, rho4 = rows[-1][1:]
    print(f"lengths in {unit:2}: w = {w4:12.4f}   C = {C4:10.2f}   rho_i = {rho4}")

# %% [markdown]
# ## Summary
#
# * A locked joint deletes a Jacobian column; ρ_S = w_S / w measures the dexterity that
#   survives, and ρ_S = 0 flags a fault-intolerant posture.
# * ρ_S depends only on null(J): ρ_S² = det P_N[S, S]; for r = 1, ρᵢ = |n̂ᵢ|.
# * Σ_S ρ_S² = C(r, f), so the worst case is at most √(C(r, f)/C(n, f)); the planar 3R
#   reaches 1/√3 exactly on θ₂ + θ₃ = kπ.
# * The condition number can improve after a failure; w, σ_min and C depend on units; ρ
#   does not.
#
# Next: notebook 2 asks what changes when the failed joint is not held by a brake but
# swings free, and corrects a formula of the source along the way.
#
# ### Checks
# The cell below asserts the numbers taught above against closed forms: (6.14), (6.15),
# (4.27), (4.30), (4.36), (4.37), the maps against (6.12) on the whole grid (with the zero
# sets and the singular postures read off the maps), and §6.4.4.

# %%
# --- (6.14) and (6.15): Pinocchio's Jacobian and the null vector at (6.13)
assert np.allclose(arm.jacobian(q613, "vx,vy"), J614, atol=1e-12)
n615 = np.array([-s3 / 2, (1 + s3) / 2, 0.0])
assert np.allclose(J614 @ n615, 0.0, atol=1e-12)
# --- (4.27) w = ||n_J|| = sqrt(7 + 2 sqrt 3) / 2 and (4.30) rho_i = |n_i| / ||n_J||
assert math.isclose(report.manipulability, math.sqrt(7 + 2 * s3) / 2, rel_tol=1e-12)
assert np.allclose(
    rho, [s3 / math.sqrt(7 + 2 * s3), (1 + s3) / math.sqrt(7 + 2 * s3), 0.0], atol=1e-12
)
assert report.failure(locked=["joint3"]).fault_intolerant
assert report.worst_case[1].joints == ("joint3",)
# --- (4.36) identity on every nonsingular grid point, (4.37) bound and where it is attained
assert np.allclose(np.sum(rho_each[:, ok] ** 2, axis=0), 1.0, atol=1e-9)
assert np.allclose(rho_each.min(axis=0)[ok], rho_min_map[ok], atol=1e-12)
assert math.isclose(ix.worst_case_bound(3, 2, 1), 1 / s3)
assert np.nanmax(rho_min_map) <= 1 / s3 + 1e-12
assert math.isclose(np.nanmax(rho_min_map), 1 / s3, rel_tol=1e-9)
on_line = ok & np.isclose(np.cos(T2 + T3) ** 2, 1.0)
assert on_line.sum() > 100 and np.allclose(rho_min_map[on_line], 1 / s3, atol=1e-9)
assert np.allclose(wc_opt.all_values, 1 / s3, atol=1e-12)
# --- maps against the closed form (6.12): w = ||n_J|| (Fig. 6.12/6.13), min w_i (Fig. 6.3),
#     min rho (Fig. 6.4)
n_grid = n_closed_form(T2, T3)  # (3, 121, 121)
assert np.allclose(w_map, np.linalg.norm(n_grid, axis=0), atol=1e-9)
assert np.allclose(w_red_min_map, np.abs(n_grid).min(axis=0), atol=1e-9)
rho_cf = np.abs(n_grid).min(axis=0) / np.linalg.norm(n_grid, axis=0).clip(1e-300)
assert np.allclose(rho_min_map[ok], rho_cf[ok], atol=1e-6)
n_sorted = np.sort(np.abs(n_grid), axis=0)
tie = n_sorted[1] - n_sorted[0] < 1e-9  # two joints equally bad
assert np.all(((worst_joint == np.argmin(np.abs(n_grid), axis=0)) | tie)[ok])
# --- the prose about the maps: rho_1 = 0 on theta3 in {0, +-180}, rho_2 = 0 on
#     theta2 = +-180, rho_3 = 0 on theta3 = +-180; singular exactly at the 9 grid points with
#     theta2, theta3 in {0, +-180 deg}
on3, on2 = np.abs(np.sin(T3)) < 1e-12, np.abs(np.sin(T2)) < 1e-12  # theta = 0 or +-pi
assert np.all(rho_each[0][on3 & ok] == 0.0)
assert np.all(rho_each[1][on2 & (np.abs(T2) > 1.0) & ok] == 0.0)
assert np.all(rho_each[2][on3 & (np.abs(T3) > 1.0) & ok] == 0.0)
assert int((~ok).sum()) == 9 and np.all(on2[~ok] & on3[~ok])
assert np.all(w_map[~ok] == 0.0) and np.all(w_map[ok] > 0.0)
# --- theta1 plays no role (6.12)
turned = theta23_map(arm, "min_relative", (1.234, 0.0, 0.0)).values  # theta1 = 1.234 rad
assert np.allclose(turned, rho_min_map, equal_nan=True, atol=1e-9)
# --- section 6.4.4: condition number sqrt(3) -> 1 after locking joint 3; rho_3 = 1/sqrt(3)
assert math.isclose(ix.condition_number(Jc), s3, rel_tol=1e-12)
assert math.isclose(ix.condition_number(Jc[:, :2]), 1.0, rel_tol=1e-12)
assert math.isclose(float(ix.relative_manipulability(Jc, 2)), 1 / s3, rel_tol=1e-12)
# --- units: w scales by 1000^2 (two linear rows), rho unchanged
assert math.isclose(rows[1][1] / rows[0][1], 1000.0**2, rel_tol=1e-9)
assert np.allclose(rows[0][3], rows[1][3], atol=1e-9)
assert rows[0][2] != rows[1][2]
print("notebook 1: all checks passed")

# %% [markdown]
# ## Exercises
#
# Short questions with a number or a joint for an answer; the solutions, each computed by
# ftpin and checked against a closed form or a second method, are in the collapsed cell at
# the end.
#
# 1. **A fatal posture.** With θ₂ = 90°, for which θ₃ in (−180°, 180°] is locking joint 2
#    fatal (ρ₂ = 0)? Use the null vector (6.12), then confirm with `ftpin.analyze`.
# 2. **Two failures of a 4-joint arm.** A planar 4R with unit links positioning its tool
#    (task `vx,vy`) has r = 2. What is the worst-case bound (4.37) for f = 2 failures, and
#    what does Σ_{|S|=2} ρ_S² equal at any non-singular posture? Check both at
#    θ = (0°, 60°, −45°, 100°), computing each ρ_S a second way, as w(J without S) / w(J)
#    from determinants.
# 3. **The condition-number example, once more.** For J = [[1, 0, 1], [0, 1, 1]] of §1.6,
#    compute all three ρᵢ. Is this J a good or a bad design for fault tolerance?

# %% [markdown]
# ### Solutions

# %% tags=["hide-cell"] jupyter={"source_hidden": true, "outputs_hidden": true}
# 1. n2 = -(s3 + s23) = -2 sin(theta3 + theta2/2) cos(theta2/2) = 0 -> theta3 = -45 or 135 deg
for t3 in (-45.0, 135.0):
    q_ex = np.radians([0.0, 90.0, t3])
    n_ex = n_closed_form(q_ex[1], q_ex[2])
    rep_ex = ftpin.analyze(arm, q_ex, task="vx,vy", failures=1)
    lock2 = rep_ex.failure(locked=["joint2"])
    print(f"theta3 = {t3:6.1f} deg: n_J = {n_ex}, rho_2 = {lock2.relative_manipulability}")
    assert abs(n_ex[1]) < 1e-12 and lock2.fault_intolerant
off_line = ftpin.analyze(arm, np.radians([0.0, 90.0, 0.0]), task="vx,vy", failures=1)
assert not off_line.failure(locked=["joint2"]).fault_intolerant  # joint 2 redundant there

# 2. bound sqrt(C(2, 2) / C(4, 2)) = sqrt(1/6); the sum of the six rho_S^2 is C(2, 2) = 1
arm_4r = ftpin.Arm.from_urdf(planar_urdf(lengths=(1.0,) * 4), tip="tool")
J_4r = arm_4r.jacobian(np.radians([0.0, 60.0, -45.0, 100.0]), "vx,vy")
rho_S = ix.relative_manipulabilities(J_4r, 2)  # the six pairs, in ix.failure_sets(4, 2) order
by_det = [
    math.sqrt(np.linalg.det(np.delete(J_4r, S, axis=1) @ np.delete(J_4r, S, axis=1).T))
    / math.sqrt(np.linalg.det(J_4r @ J_4r.T))
    for S in ix.failure_sets(4, 2)
]
print("bound:", ix.worst_case_bound(4, 2, 2), " sum rho_S^2:", np.sum(rho_S**2))
assert math.isclose(ix.worst_case_bound(4, 2, 2), math.sqrt(1 / 6), rel_tol=1e-12)
assert np.allclose(rho_S, by_det, atol=1e-12)
assert math.isclose(float(np.sum(rho_S**2)), math.comb(2, 2), rel_tol=1e-12)

# 3. the null vector is the cross product of the rows, (-1, -1, 1): every rho_i = 1/sqrt(3),
#    the bound: this J is optimally fault tolerant although its condition number "improves"
n_c = np.cross(Jc[0], Jc[1])
rho_c = ix.relative_manipulabilities(Jc, 1)
print("n_J =", n_c, " rho_i =", rho_c)
assert np.allclose(rho_c, np.abs(n_c) / np.linalg.norm(n_c), atol=1e-12)
assert np.allclose(rho_c, 1 / s3, atol=1e-12)
