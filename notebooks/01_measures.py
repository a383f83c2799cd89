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
# the repository summarises the math, with ftpin's corrections to the dissertation. Everything below is computed by ftpin from Pinocchio, and
# the last cell checks the numbers the text teaches against closed forms.

# %%
import math

import matplotlib.pyplot as plt
import numpy as np
import pinocchio as pin

import ftpin
from ftpin import indices as ix
from ftpin.analysis.maps import configuration_map

# %matplotlib inline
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
# J = [[−l₁s₁ − l₂s₁₂ − l₃s₁₂₃, −l₂s₁₂ − l₃s₁₂₃, −l₃s₁₂₃], [l₁c₁ + l₂c₁₂ + l₃c₁₂₃, l₂c₁₂ + l₃c₁₂₃, l₃c₁₂₃]].
#
# ftpin reads any URDF; this one is written inline (the links are 10 kg uniform thin rods,
# which notebook 2 needs). The task `"vx,vy"` selects the two rows of the tool's linear
# velocity: m = 2 task dimensions, n = 3 joints, **r = n − m = 1 degree of redundancy**.

# %%
def planar_urdf(lengths=(1.0, 1.0, 1.0), mass=10.0):
    """URDF of a planar nR arm: links along x, joints about z, uniform thin rods."""
    parts = [f'<robot name="planar{len(lengths)}r">', '<link name="base_link"/>']
    parent, x = "base_link", 0.0
    for k, length in enumerate(lengths, start=1):
        rod = mass * length**2 / 12.0  # I = m l^2 / 12 about the rod's centre
        parts.append(
            f'<joint name="joint{k}" type="revolute"><parent link="{parent}"/>'
            f'<child link="link{k}"/><origin xyz="{x} 0 0"/><axis xyz="0 0 1"/>'
            '<limit lower="-3.1416" upper="3.1416" effort="100" velocity="2"/></joint>'
        )
        parts.append(
            f'<link name="link{k}"><inertial><origin xyz="{length / 2} 0 0"/>'
            f'<mass value="{mass}"/><inertia ixx="1e-9" iyy="{rod}" izz="{rod}" '
            'ixy="0" ixz="0" iyz="0"/></inertial></link>'
        )
        parent, x = f"link{k}", length
    parts.append(
        f'<joint name="tool_joint" type="fixed"><parent link="{parent}"/>'
        f'<child link="tool"/><origin xyz="{x} 0 0"/></joint><link name="tool"/></robot>'
    )
    return "\n".join(parts)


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


# %%
def joint_points(arm, q):
    """World positions of the joints and of the tool (x, y), from Pinocchio."""
    pin.framesForwardKinematics(arm.model, arm.data, arm.to_pinocchio(q))
    pts = [arm.data.oMi[arm.model.getJointId(j)].translation[:2] for j in arm.joint_names]
    pts.append(arm.data.oMf[arm.tip_id].translation[:2])
    return np.array(pts)


def ellipse(M, centre, scale=1.0, n=200):
    """Image of the unit circle under the 2 x k map M (k >= 2): the ellipse M M^T."""
    U, s, _ = np.linalg.svd(M)
    t = np.linspace(0, 2 * np.pi, n)
    s = np.pad(s, (0, 2 - len(s)))
    return centre + scale * (U @ (s[:, None] * np.vstack([np.cos(t), np.sin(t)]))).T


def draw_arm(ax, arm, q, failed=(), colour="k", label=None):
    P = joint_points(arm, q)
    ax.plot(P[:, 0], P[:, 1], "-", color=colour, lw=3, label=label)
    for k, p in enumerate(P[:-1]):
        bad = k in failed
        ax.plot(*p, "o", ms=10, mfc="tab:red" if bad else "w", mec=colour, mew=2)
    ax.plot(*P[-1], "s", color=colour, ms=6)
    ax.set_aspect("equal")
    return P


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
print("w(J without column i) / w(J):",
      [ix.manipulability(np.delete(J, i, axis=1)) / ix.manipulability(J) for i in range(3)])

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
q_opt = np.radians([0.0, 70.0, -70.0])          # theta2 + theta3 = 0
wc_opt = ix.worst_case(arm.jacobian(q_opt, "vx,vy"), 1)
print("at (0, 70, -70) deg: every rho_i =", wc_opt.all_values, " worst =", wc_opt.value)

# the projector form (4.34), by hand
N = ix.null_space(J)                               # (3, 1), orthonormal
P = np.eye(3) - np.linalg.pinv(J) @ J              # I - J^+ J
print("N N^T == I - J^+ J:", np.allclose(N @ N.T, P), "  diag P_N =", np.diag(P))


# %% [markdown]
# ## 1.5 Maps over the joint space (Figures 6.3, 6.4, 6.10–6.13)
#
# By (6.12) none of these measures depends on θ₁ (rotating the whole arm about its base
# rotates J but keeps its null space and singular values), so the dissertation draws them over
# (θ₂, θ₃). `ftpin.analysis.maps.configuration_map(arm, index, joints, ...)` evaluates any
# index on a grid over two joints with the others fixed (batched Pinocchio calls and
# batched index math); `ftpin map` does the same from the command line and saves the
# plot and the raw grid. A 121 × 121 grid over (θ₂, θ₃), θ₁ = 0:

# %%
def planar_map(index, q_fixed=(0.0, 0.0, 0.0)):
    return configuration_map(arm, index, ["joint2", "joint3"], grid=121, x_range=(-math.pi, math.pi),
                             y_range=(-math.pi, math.pi), q=np.array(q_fixed), task="vx,vy", progress=False)


maps = {name: planar_map(name) for name in
        ("min_reduced", "min_relative", "condition_number", "manipulability",
         "relative:joint1", "relative:joint2", "relative:joint3")}
deg = np.degrees(maps["min_relative"].x)                      # grid of theta2 (= grid of theta3)
T2, T3 = np.meshgrid(maps["min_relative"].x, maps["min_relative"].y)   # values[i, j] at (x[j], y[i])
w_map = maps["manipulability"].values                          # Fig. 6.12 / 6.13
cond_map = maps["condition_number"].values                     # Fig. 6.10 / 6.11
rho_min_map = maps["min_relative"].values                      # Fig. 6.4
w_red_min_map = maps["min_reduced"].values                     # Fig. 6.3
rho_each = np.stack([maps[f"relative:joint{k}"].values for k in (1, 2, 3)])   # (3, 121, 121)
ok = ~np.isnan(rho_min_map)
worst_joint = np.where(ok, np.nanargmin(np.where(ok, rho_each, 1.0), axis=0), -1)
print("grid", rho_min_map.shape, "| singular points:", int((~ok).sum()), "|", maps["min_relative"].label)

# %%
fig, axes = plt.subplots(2, 2, figsize=(12, 10))
ext = dict(levels=20, cmap="viridis")
panels = [
    (w_red_min_map, "Fig. 6.3  min_i w_i (reduced manipulability)"),
    (rho_min_map, "Fig. 6.4  min_i rho_i (relative manipulability)"),
    (np.log10(np.clip(cond_map, 1, 1e3)), "Fig. 6.11  log10 condition number (clipped at 1e3)"),
    (w_map, "Fig. 6.13  manipulability w"),
]
for ax, (Z, title) in zip(axes.ravel(), panels, strict=True):
    cs = ax.contourf(deg, deg, Z, **ext)
    fig.colorbar(cs, ax=ax)
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("theta2 [deg]")
    ax.set_ylabel("theta3 [deg]")
ax = axes[0, 1]
for k in (-1, 0, 1):                                         # theta2 + theta3 = k pi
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
#   θ₃ = 0 or ±180° (joint 1 becomes useless), θ₃ + θ₂/2 = kπ (joint 2) and
#   θ₂ + θ₃/2 = kπ (joint 3). At θ₂ = θ₃ = 0 (arm stretched) J is singular and ρ undefined.
# * **Fig. 6.3** (min wᵢ) has the same zero set but mixes in the overall dexterity w.
# * **Figs. 6.11 / 6.13**: the condition number blows up and w vanishes only at the nine
#   singular postures with θ₂, θ₃ ∈ {0, ±180°} (links stretched or folded); neither says
#   anything about *which* joint's failure hurts.
#
# The surface view of the dissertation's mesh plots (Figs. 6.10 and 6.12):

# %%
fig = plt.figure(figsize=(12, 4.5))
for k, (Z, title) in enumerate([(np.clip(cond_map, 1, 30), "Fig. 6.10  condition number (clipped at 30)"),
                                (w_map, "Fig. 6.12  manipulability w")]):
    ax = fig.add_subplot(1, 2, k + 1, projection="3d")
    ax.plot_surface(np.degrees(T2), np.degrees(T3), Z, cmap="viridis", rstride=3, cstride=3, lw=0)
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("theta2")
    ax.set_ylabel("theta3")
plt.show()

fig, ax = plt.subplots(figsize=(5.5, 4.5))
cs = ax.contourf(deg, deg, worst_joint + 1,
                 levels=[-0.5, 0.5, 1.5, 2.5, 3.5], colors=["w", "tab:blue", "tab:orange", "tab:green"])
cb = fig.colorbar(cs, ticks=[1, 2, 3])
cb.set_label("worst joint to lose")
ax.set_title("Which locked joint is the worst, over (theta2, theta3)", fontsize=10)
ax.set_xlabel("theta2 [deg]")
ax.set_ylabel("theta3 [deg]")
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
print("C(J) =", ix.condition_number(Jc), "  C(J without column 3) =",
      ix.condition_number(Jc[:, :2]))
print("w(J) =", ix.manipulability(Jc), "  w_3 =", ix.reduced_manipulability(Jc, 2),
      "  rho_3 =", ix.relative_manipulability(Jc, 2))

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
    rows.append((unit, ix.manipulability(J4), ix.condition_number(J4),
                 ix.relative_manipulabilities(J4, 1)))
    print(f"lengths in {unit:2}: w = {rows[-1][1]:12.4f}   C = {rows[-1][2]:10.2f}   rho_i = {rows[-1][3]}")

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
# The last cell asserts the numbers taught above against closed forms: (6.14), (6.15),
# (4.27), (4.30), (4.36), (4.37), the maps against (6.12) on the whole grid, and §6.4.4.

# %%
# --- (6.14) and (6.15): Pinocchio's Jacobian and the null vector at (6.13)
assert np.allclose(arm.jacobian(q613, "vx,vy"), J614, atol=1e-12)
n615 = np.array([-s3 / 2, (1 + s3) / 2, 0.0])
assert np.allclose(J614 @ n615, 0.0, atol=1e-12)
# --- (4.27) w = ||n_J|| = sqrt(7 + 2 sqrt 3) / 2 and (4.30) rho_i = |n_i| / ||n_J||
assert math.isclose(report.manipulability, math.sqrt(7 + 2 * s3) / 2, rel_tol=1e-12)
assert np.allclose(rho, [s3 / math.sqrt(7 + 2 * s3), (1 + s3) / math.sqrt(7 + 2 * s3), 0.0], atol=1e-12)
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
n_grid = n_closed_form(T2, T3)                                   # (3, 121, 121)
assert np.allclose(w_map, np.linalg.norm(n_grid, axis=0), atol=1e-9)
assert np.allclose(w_red_min_map, np.abs(n_grid).min(axis=0), atol=1e-9)
rho_cf = np.abs(n_grid).min(axis=0) / np.linalg.norm(n_grid, axis=0).clip(1e-300)
assert np.allclose(rho_min_map[ok], rho_cf[ok], atol=1e-6)
n_sorted = np.sort(np.abs(n_grid), axis=0)
tie = n_sorted[1] - n_sorted[0] < 1e-9                          # two joints equally bad
assert np.all(((worst_joint == np.argmin(np.abs(n_grid), axis=0)) | tie)[ok])
# --- theta1 plays no role (6.12)
assert np.allclose(planar_map("min_relative", (1.234, 0.0, 0.0)).values, rho_min_map, equal_nan=True, atol=1e-9)
# --- section 6.4.4: condition number sqrt(3) -> 1 after locking joint 3; rho_3 = 1/sqrt(3)
assert math.isclose(ix.condition_number(Jc), s3, rel_tol=1e-12)
assert math.isclose(ix.condition_number(Jc[:, :2]), 1.0, rel_tol=1e-12)
assert math.isclose(float(ix.relative_manipulability(Jc, 2)), 1 / s3, rel_tol=1e-12)
# --- units: w scales by 1000^2 (two linear rows), rho unchanged
assert math.isclose(rows[1][1] / rows[0][1], 1000.0**2, rel_tol=1e-9)
assert np.allclose(rows[0][3], rows[1][3], atol=1e-9)
assert rows[0][2] != rows[1][2]
print("notebook 1: all checks passed")
