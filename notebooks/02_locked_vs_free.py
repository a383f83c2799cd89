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
# # 2 · Locked versus free-swinging failures: dynamic indices
#
# Notebook 1 assumed a failed joint is **locked** by its brake. Without a brake (or when
# the brake fails too) the joint becomes **free-swinging**: it carries zero torque and
# moves however the rest of the arm drives it. Kinematics cannot tell these apart, but
# the dynamics can: the same configuration may be harmless with a locked joint and fatal
# with a free one. This notebook teaches
#
# 1. the dynamic manipulability d = w(J H⁻¹) (4.8) and its meaning (tool accelerations per
#    unit torque);
# 2. the free-swinging index (4.19)–(4.20) and the dissertation's example (6.21)–(6.25) where a free
#    joint 3 is fatal and a locked one is not;
# 3. **the locked-joint index: the published formula (4.10) versus the physical one**
#    implied by the equation of motion (4.7) (docs/theory.md §3), and a Pinocchio simulation that
#    decides which one the dynamics obey;
# 4. the maps of Figures 6.6–6.9.
#
# Reading time about 15 minutes; equation numbers are those of the dissertation (chapters 4, 6).

# %%
import math

import matplotlib.pyplot as plt
import numpy as np
import pinocchio as pin
from planar import draw_arm, draw_theta23_surface, ellipse, planar_urdf, theta23_map

import ftpin
from ftpin import indices as ix

np.set_printoptions(precision=4, suppress=True)


# %% [markdown]
# ## 2.1 Equations of motion with failed joints
#
# The arm obeys H(θ) θ̈ + b(θ, θ̇) = τ (4.5), H the n × n joint-space inertia (symmetric
# positive definite), b the Coriolis, centrifugal and gravity torques. Split the joints
# into active ones A and passive ones P.
#
# * **Free-swinging** P: their torque is zero, so (4.6)
#   [[H_AA, H_AP], [H_PA, H_PP]] [θ̈_A; θ̈_P] + [b_A; b_P] = [τ_A; 0]:
#   the passive joints accelerate too, θ̈ = H⁻¹(τ − b) with τ_P = 0.
# * **Locked** P: θ̇_P = θ̈_P = 0, their rows become brake reactions, and what remains is
#   (4.7)  **H_AA θ̈_A + b_A = τ_A**: the arm *is* the smaller arm with inertia H_AA.
#
# At rest (b = 0 here: zero velocity, and gravity along −z does no work on a horizontal
# planar arm), unit joint torques produce tool accelerations ẍ = J H⁻¹ τ. Yoshikawa's
# **dynamic manipulability** d = w(J H⁻¹) (4.8) measures that acceleration ellipse;
# Theorem 2 writes it as d = w(J) w(Nᵀ H) / det H (4.9). For this task d has the unit
# 1/(kg²·m²) (docs/theory.md §1, Units). The arm is notebook 1's, from `notebooks/planar.py`.


# %%
arm = ftpin.Arm.from_urdf(planar_urdf(), tip="tool")
print(arm, arm.joint_names)


# %% [markdown]
# ## 2.2 The inertia matrix: Pinocchio's CRBA against the dissertation's (6.16)
#
# With uniform rods (rᵢ = lᵢ/2, Iᵢ = m l²/12, m = 10 kg) the dissertation derives (6.16)
#
# H = [[40 + 30c₂ + 10c₃ + 10c₂₃, 50/3 + 15c₂ + 10c₃ + 5c₂₃, 10/3 + 5c₃ + 5c₂₃],
#      [·, 50/3 + 10c₃, 10/3 + 5c₃], [·, ·, 10/3]]
#
# and det H (6.17) = 250 (112/27 − 3c₂² − 7/3 c₃² − 4/3 c₂₃² + 3 c₂c₃c₂₃). (The printed
# h₂₂ of (6.16) reads 50/3 + 15c₃; the dissertation's own coefficients give a₂ + a₃ + 2b₃c₃ =
# 50/3 + 10c₃, which is also what its (6.22) and Pinocchio's CRBA give.) At (6.21),
# θ = (0°, 0°, 60°), it is (6.22): H = (5/6)[[96, 47, 10], [47, 26, 7], [10, 7, 4]].


# %%
def H_closed_form(t2, t3):
    c2, c3, c23 = np.cos(t2), np.cos(t3), np.cos(t2 + t3)
    h11 = 40 + 30 * c2 + 10 * c3 + 10 * c23
    h12 = 50 / 3 + 15 * c2 + 10 * c3 + 5 * c23
    h13 = 10 / 3 + 5 * c3 + 5 * c23
    h22 = 50 / 3 + 10 * c3
    h23 = 10 / 3 + 5 * c3
    h33 = 10 / 3 + 0 * c2
    return np.array([[h11, h12, h13], [h12, h22, h23], [h13, h23, h33]])


def detH_closed_form(t2, t3):  # (6.17)
    c2, c3, c23 = np.cos(t2), np.cos(t3), np.cos(t2 + t3)
    return 250 * (112 / 27 - 3 * c2**2 - 7 / 3 * c3**2 - 4 / 3 * c23**2 + 3 * c2 * c3 * c23)


q621 = np.radians([0.0, 0.0, 60.0])
H = arm.inertia(q621)
H622 = 5 / 6 * np.array([[96.0, 47, 10], [47, 26, 7], [10, 7, 4]])
print(H)
print(
    "max |H - (6.22)| =",
    np.abs(H - H622).max(),
    "   det H =",
    np.linalg.det(H),
    "  (6.17):",
    detH_closed_form(q621[1], q621[2]),
)

# %% [markdown]
# ## 2.3 Free joint 3 is fatal, locked joint 3 is not (6.21)–(6.25)
#
# At (6.21) the Jacobian is (6.23) J = ½[[−√3, −√3, −√3], [5, 3, 1]] and the canonical null
# vector (6.24) n_J = (√3/2)(1, −2, 1). Kinematically every joint is redundant here:
# ρ₃ = |n̂₃| = 1/√6 ≠ 0, so **locking** joint 3 leaves full control of the tool.
#
# A **free** joint i is different. The tool acceleration is J H⁻¹ τ with τᵢ = 0, so the
# reachable accelerations are spanned by the columns of J H⁻¹ other than i:
# d^u_i = w((J H⁻¹) without column i) (4.19). The null space of J H⁻¹ is spanned by H n_J,
# so for r = 1 (4.20)
#
# d^u_i = |(H n_J)ᵢ| / det H.
#
# Here (6.25) H n_J = 5√3 (1, 1/6, 0): its third component vanishes, so with joint 3
# swinging free **the tool loses a direction of acceleration** (Figure 6.5): the torque
# the two active joints must apply to move the tool along it would also swing joint 3.

# %%
s3 = math.sqrt(3.0)
J = arm.jacobian(q621, task="vx,vy")
n624 = s3 / 2 * np.array([1.0, -2.0, 1.0])
print("J (6.23):\n", J)
print(
    "J n_J =",
    J @ n624,
    "   H n_J =",
    H @ n624,
    " (6.25): 5 sqrt3 (1, 1/6, 0) =",
    5 * s3 * np.array([1, 1 / 6, 0]),
)

report = ftpin.analyze(arm, q621, task="vx,vy", failures=1)
print(report)


# %% [markdown]
# The acceleration ellipses make it visible: unit-norm torques on the active joints,
# pushed through the equations of motion. With joint 3 locked the ellipse keeps its two
# dimensions; with joint 3 free it collapses to a segment.


# %%
Hinv = np.linalg.inv(H)
M_full = J @ Hinv  # all joints active
M_free3 = (J @ Hinv)[:, :2]  # tau_3 = 0
M_lock3 = J[:, :2] @ np.linalg.inv(H[:2, :2])  # (4.7): H_AA qdd_A = tau_A

fig, axes = plt.subplots(1, 3, figsize=(14, 4.2), sharex=True, sharey=True)
cases = [
    (M_full, (), f"intact: d = {ix.dynamic_manipulability(J, H):.5f}"),
    (M_lock3, (2,), f"joint 3 locked: d = {ix.dynamic_locked(J, H, 2):.5f}"),
    (M_free3, (2,), f"joint 3 free: d = {ix.dynamic_free(J, H, 2):.2g}"),
]
for ax, (M, failed, title) in zip(axes, cases, strict=True):
    P = draw_arm(ax, arm, q621, failed)
    E = ellipse(M, P[-1], scale=20.0)
    ax.fill(E[:, 0], E[:, 1], alpha=0.35, color="tab:purple")
    ax.plot(E[:, 0], E[:, 1], color="tab:purple")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
fig.suptitle("Planar 3R at (6.21): tool accelerations from unit torque (scaled x20)")
fig.tight_layout()
plt.show()

# %% [markdown]
# ## 2.4 The locked-joint index: the published formula and the physical one
#
# The dissertation defines the locked-joint dynamic index by deleting the locked rows and columns
# of the **inverse** inertia (4.10), (4.11), (6.5):
#
# published:  d^l_L = w(J_A (H⁻¹)_AA),  for one joint and na = m: wᵢ(J) hᵢᵢ / det H (4.14).
#
# But its own equation of motion for locked joints (4.7) is H_AA θ̈_A = τ_A − b_A, which
# gives the tool accelerations ẍ = J_A (H_AA)⁻¹ τ_A, i.e.
#
# physical:  d^l_L = w(J_A (H_AA)⁻¹),
#
# with H_AA the inertia with the locked rows and columns deleted: exactly the inertia of
# the Pinocchio model with L locked (`buildReducedModel` + `crba`). The two are not the
# same matrix: (H⁻¹)_AA = (H_AA − H_AL H_LL⁻¹ H_LA)⁻¹ is the inverse of a Schur complement.
# For one locked joint with na = m both are scalars times |det J_A|:
#
# published = |det J_A| · h_LL / det H,  physical = |det J_A| / det H_AA,
#
# so published / physical = h_LL (H⁻¹)_LL ≥ 1 (Cauchy–Schwarz in the inner product of the
# SPD matrix H): **for a single locked joint the published formula always overstates the
# locked arm's dynamic dexterity**. At (6.21) with joint 3 locked: published 0.011765
# (the dissertation's (6.20)), physical 0.004345 [1/(kg²·m²)]. ftpin reports
# the physical one as `dynamic_locked` and keeps the published one as
# `dynamic_locked_published` so the dissertation's figures can still be reproduced.

# %%
f3 = report.failure(locked=["joint3"])
d_pub3, d_phys3 = f3.dynamic_locked_published, f3.dynamic_locked
assert d_pub3 is not None and d_phys3 is not None  # None only for an arm without inertia
detJA = abs(np.linalg.det(J[:, :2]))
print(
    "published  w(J_A (H^-1)_AA) =",
    d_pub3,
    "  closed form |det J_A| h33 / det H =",
    detJA * H[2, 2] / np.linalg.det(H),
)
print(
    "physical   w(J_A (H_AA)^-1) =",
    d_phys3,
    "  closed form |det J_A| / det H_AA =",
    detJA / np.linalg.det(H[:2, :2]),
)
print("ratio =", d_pub3 / d_phys3, " = h33 (H^-1)_33 =", H[2, 2] * Hinv[2, 2])

# %% [markdown]
# ## 2.5 Which one do the dynamics obey? Ask the simulator
#
# Two independent experiments, neither of which uses the index formulas:
#
# **(a) The reduced model.** `arm.locked(["joint3"], q)` builds the arm with joint 3 fixed
# by `pinocchio.buildReducedModel`. Pinocchio's articulated-body algorithm `aba` gives
# its joint accelerations for any torque. Feeding unit torques around the circle
# ‖τ_A‖ = 1 and mapping the accelerations to the tool traces the true acceleration
# ellipse of the locked arm; its area is π · d.
#
# **(b) A brake in the full model.** Keep all three joints and let a stiff, damped brake
# hold joint 3: τ₃ = −K(θ₃ − θ₃⁰) − D θ̇₃. Integrate the full model with `aba` under a
# constant torque on joints 1, 2. As K grows the brake holds better, and the tool's
# acceleration converges to what a locked joint really gives.

# %%
locked_arm = arm.locked(["joint3"], q621)
mdl, dat = locked_arm.model, locked_arm.model.createData()
q_red = locked_arm.to_pinocchio(locked_arm.q_ref)
v0 = np.zeros(mdl.nv)
J_A = locked_arm.jacobian(locked_arm.q_ref, "vx,vy")  # = J[:, :2]


def tool_acc_locked(tau):
    return J_A @ pin.aba(mdl, dat, q_red, v0, np.asarray(tau, float))


# (a) the acceleration map of the locked arm, column by column from aba
M_aba = np.column_stack([tool_acc_locked(e) for e in np.eye(2)])
d_aba = abs(np.linalg.det(M_aba))
print("aba on the reduced model: |det(J_A qdd/tau)| =", d_aba)
print("  physical index  :", f3.dynamic_locked)
print("  published index :", f3.dynamic_locked_published)

# and what (H^-1)_AA is: aba on the FULL model with tau_3 = 0 (joint 3 free), active rows
full_dat = arm.model.createData()
q_full, v_full = arm.to_pinocchio(q621), np.zeros(arm.model.nv)
qdd_free = np.column_stack(
    [pin.aba(arm.model, full_dat, q_full, v_full, np.r_[e, 0.0]) for e in np.eye(2)]
)
print(
    "aba, full model, tau_3 = 0: qdd_A per unit tau_A =\n",
    qdd_free[:2],
    "\n(H^-1)_AA =\n",
    Hinv[:2, :2],
)
print("  ... and joint 3 does move: qdd_3 per unit tau_A =", qdd_free[2])

t = np.linspace(0, 2 * np.pi, 73)
taus = np.column_stack([np.cos(t), np.sin(t)])
acc = np.array([tool_acc_locked(tau) for tau in taus])
M_pub = J[:, :2] @ Hinv[:2, :2]
fig, ax = plt.subplots(figsize=(6, 5))
for M, style, label in [
    (M_lock3, "-", "physical  J_A (H_AA)^-1"),
    (M_pub, "--", "published J_A (H^-1)_AA"),
]:
    E = ellipse(M, np.zeros(2))
    ax.plot(E[:, 0], E[:, 1], style, lw=2, label=f"{label}: area/pi = {abs(np.linalg.det(M)):.6f}")
ax.plot(acc[:, 0], acc[:, 1], "k.", label="aba, reduced model (joint 3 locked)")
ax.set_aspect("equal")
ax.grid(alpha=0.3)
ax.legend(fontsize=8, loc="lower left")
ax.set_xlabel(r"$\ddot x$ [m/s$^2$]")
ax.set_ylabel(r"$\ddot y$ [m/s$^2$]")
ax.set_title("Tool accelerations for unit torques [N m] on joints 1, 2", fontsize=10)
plt.show()

# %%
# (b) the full 3-joint model with a stiff brake on joint 3, integrated with aba
full, fdat = arm.model, arm.model.createData()
tau_A = np.array([1.0, -0.5])  # constant torque [N m]
acc_true = tool_acc_locked(tau_A)


def simulate_brake(K, T=0.05, dt=2e-5):
    D = 2.0 * math.sqrt(K * H[2, 2])  # about critically damped
    q, v = q621.copy(), np.zeros(3)
    vt = []
    for _ in range(round(T / dt)):
        tau = np.array([tau_A[0], tau_A[1], -K * (q[2] - q621[2]) - D * v[2]])
        a = pin.aba(full, fdat, arm.to_pinocchio(q), v, tau)
        v = v + dt * a  # semi-implicit Euler
        q = q + dt * v
        vt.append(arm.jacobian(q, "vx,vy") @ v)
    return np.array(vt), dt


brakes = {}
for K in (1e2, 1e4, 1e6):
    vt, dt = simulate_brake(K)
    brakes[K] = vt[-1] / (len(vt) * dt)  # mean tool acceleration
    print(f"brake K = {K:8.0e} N m/rad: mean tool acceleration over 50 ms = {brakes[K]}")
print("reduced model (locked) aba  :", acc_true)
print("published model J_A (H^-1)_AA tau_A:", M_pub @ tau_A)
print("joint 3 free (tau_3 = 0)    :", M_free3 @ tau_A)


# %% [markdown]
# Both experiments agree: the reduced model's accelerations fill the **physical** ellipse
# exactly, and a brake of growing stiffness converges to them, not to the published
# prediction. What does the published formula describe, then? (H⁻¹)_AA τ_A is the
# active joints' acceleration when joint 3 has zero torque, i.e. swings free (`aba` on the
# full model with τ₃ = 0 returns exactly that, and a non-zero θ̈₃); pairing it with J_A
# pretends at the same time that joint 3 does not move. It is a mixture of the
# free and the locked arm that no physical arm realises.
#
# ## 2.6 Maps over (θ₂, θ₃): Figures 6.6–6.9
#
# The dissertation draws the joint-3 indices over (θ₂, θ₃) (θ₁ plays no role). With r = 1 and
# the canonical null vector (6.12), (4.20) gives the free index (the dissertation's (6.19); its
# preceding sentence says "locked", but the superscript u and the formula are the free
# case)
#
# d^u_3 = |s₂| / (50 (112/9 − 9c₂² − 7c₃² − 4c₂₃² + 9c₂c₃c₂₃)) = (5/3)|s₂| / det H,
#
# and the published locked index (6.20) d^l_3 = |s₂ + s₂₃| / (25 (…)) = h₃₃ |n₃| / det H.
# The physical one is |n₃| / det H_AA with H_AA the upper-left 2 × 2 block of (6.16).


# %%
m_free = theta23_map(arm, "dynamic_free:joint3")  # Fig. 6.6 / 6.7
d_free, d_pub, d_phys = (
    m_free.values,
    theta23_map(arm, "dynamic_locked_published:joint3").values,
    theta23_map(arm, "dynamic_locked:joint3").values,
)  # Fig. 6.8 / 6.9, physical
deg = np.degrees(m_free.x)
T2, T3 = np.meshgrid(m_free.x, m_free.y)  # values[i, j] at (x[j], y[i])

fig = plt.figure(figsize=(15, 9))
panels = [
    (d_free, "Fig. 6.6/6.7  joint 3 free  d^u_3"),
    (d_pub, "Fig. 6.8/6.9  joint 3 locked, published (6.20)"),
    (d_phys, "joint 3 locked, physical  w(J_A (H_AA)^-1)"),
]
d_unit = r"$d$ [1/(kg$^2$ m$^2$)]"
for k, (Z, title) in enumerate(panels):
    draw_theta23_surface(fig.add_subplot(2, 3, k + 1, projection="3d"), T2, T3, Z, title, d_unit)
    ax2 = fig.add_subplot(2, 3, k + 4)
    cs = ax2.contourf(deg, deg, Z, levels=20, cmap="viridis")
    fig.colorbar(cs, ax=ax2, label=d_unit)
    ax2.set_xlabel(r"$\theta_2$ [deg]")
    ax2.set_ylabel(r"$\theta_3$ [deg]")
plt.tight_layout()
plt.show()

# %% [markdown]
# * **Free joint 3** (Figs. 6.6/6.7): zero on the lines θ₂ = 0 and θ₂ = ±180°, for *every*
#   θ₃: a free-swinging joint 3 is fatal whenever links 1 and 2 are aligned.
# * **Locked joint 3** (Figs. 6.8/6.9): zero where s₂ + s₂₃ = 2 sin(θ₂ + θ₃/2) cos(θ₃/2) = 0,
#   i.e. θ₃ = ±180° and θ₃ = 2kπ − 2θ₂: the kinematic zero set of ρ₃ (notebook 1).
# * The physical and the published maps have the same zeros (det H_AA > 0) but different
#   heights; the ratio h₃₃ (H⁻¹)₃₃ ≥ 1 is plotted below.

# %%
ratio = d_pub / np.where(d_phys > 0, d_phys, np.nan)
fig, ax = plt.subplots(figsize=(6, 4.5))
cs = ax.contourf(deg, deg, ratio, levels=20, cmap="magma")
fig.colorbar(cs, ax=ax, label="published / physical [1]")
ax.plot(0, 60, "c*", ms=14, label="(6.21)")
ax.legend()
ax.set_xlabel(r"$\theta_2$ [deg]")
ax.set_ylabel(r"$\theta_3$ [deg]")
ax.set_title("How much (4.10) overstates the locked-joint index", fontsize=10)
plt.show()
print("ratio range over the grid:", np.nanmin(ratio), "to", np.nanmax(ratio))

# %% [markdown]
# ## Summary
#
# * A free-swinging joint removes a column of J H⁻¹, not of J: the null space that matters
#   is that of J H⁻¹, spanned by H n_J (4.20). At (6.21) a free joint 3 is fatal while a
#   locked joint 3 is harmless.
# * The locked-joint dynamic index is w(J_A (H_AA)⁻¹), from (4.7); the dissertation's (4.10)
#   w(J_A (H⁻¹)_AA) overstates it by h_LL (H⁻¹)_LL ≥ 1 for one locked joint. Pinocchio's
#   `aba` on the reduced model, and a stiff brake in the full model, both follow the
#   physical formula.
#
# ### Checks
# The cell below asserts (6.22), (6.17), (6.25), the two locked-joint values 0.011765 and
# 0.004345, the simulations, and the maps against (6.19), (6.20) and (6.16) on the grid.

# %%
# --- (6.22), (6.17): CRBA against the dissertation's closed-form inertia
assert np.allclose(H, H622, atol=1e-9)
assert math.isclose(np.linalg.det(H), detH_closed_form(0.0, math.radians(60)), rel_tol=1e-9)
Qc = np.stack([np.zeros(T2.size), T2.ravel(), T3.ravel()], axis=1)[::37]  # CRBA vs (6.16)
assert np.allclose(
    arm.inertia(Qc), np.moveaxis(H_closed_form(Qc[:, 1], Qc[:, 2]), (0, 1), (-2, -1)), atol=1e-9
)
# --- (6.23)-(6.25): free joint 3 fatal, locked joint 3 fine (rho_3 = 1/sqrt 6)
assert np.allclose(J, 0.5 * np.array([[-s3, -s3, -s3], [5, 3, 1]]), atol=1e-12)
assert np.allclose(H @ n624, 5 * s3 * np.array([1, 1 / 6, 0]), atol=1e-9)
assert report.failure(free=["joint3"]).dynamic_free == 0.0
assert report.failure(free=["joint3"]).fault_intolerant
assert f3.relative_manipulability is not None
assert math.isclose(f3.relative_manipulability, 1 / math.sqrt(6), rel_tol=1e-9)
# --- the two locked-joint formulas: published 0.011765 (6.20), physical 0.004345
#     (docs/theory.md §3)
assert round(d_pub3, 6) == 0.011765
assert round(d_phys3, 6) == 0.004345
assert math.isclose(d_pub3, (s3 / 2) * (10 / 3) / np.linalg.det(H622), rel_tol=1e-9)
assert math.isclose(d_phys3, (s3 / 2) / np.linalg.det(H622[:2, :2]), rel_tol=1e-9)
# --- simulation (a): aba on the reduced model gives the physical index, not the published one
assert math.isclose(d_aba, d_phys3, rel_tol=1e-9)
assert abs(d_aba - d_pub3) > 1e-3
assert np.allclose(qdd_free[:2], Hinv[:2, :2], atol=1e-9) and np.abs(qdd_free[2]).max() > 1e-3
# --- simulation (b): a stiffer brake converges to the reduced model's acceleration
err = {K: np.linalg.norm(a - acc_true) / np.linalg.norm(acc_true) for K, a in brakes.items()}
assert err[1e6] < 0.02 and err[1e6] < err[1e4] < err[1e2]
assert np.linalg.norm(brakes[1e6] - M_pub @ tau_A) > 10 * np.linalg.norm(brakes[1e6] - acc_true)
# --- maps against the dissertation's closed forms (6.19), (6.20) and the physical closed form
c2, c3, c23 = np.cos(T2), np.cos(T3), np.cos(T2 + T3)
X = 112 / 9 - 9 * c2**2 - 7 * c3**2 - 4 * c23**2 + 9 * c2 * c3 * c23
assert np.allclose(d_free, np.abs(np.sin(T2)) / (50 * X), atol=1e-9)
aligned = np.abs(np.sin(m_free.x)) < 1e-12  # columns theta2 = 0, +-180 deg: a free joint 3 fatal
assert aligned.sum() == 3 and np.all(d_free[:, aligned] == 0.0) and np.all(d_free[:, ~aligned] > 0)
assert np.allclose(d_pub, np.abs(np.sin(T2) + np.sin(T2 + T3)) / (25 * X), atol=1e-9)
Hcf = H_closed_form(T2, T3)
detHAA = Hcf[0, 0] * Hcf[1, 1] - Hcf[0, 1] ** 2
assert np.allclose(d_phys, np.abs(np.sin(T2) + np.sin(T2 + T3)) / detHAA, atol=1e-9)
assert np.nanmin(ratio) >= 1.0 - 1e-9
print("notebook 2: all checks passed")

# %% [markdown]
# ## Exercises
#
# Solutions in the collapsed cell below, each checked against a closed form or a
# simulation.
#
# 1. **Free joint 1.** At (6.21), what is the free-swinging index of joint 1,
#    d^u₁ = |(H n_J)₁| / det H (4.20)? Compare it with the intact d.
# 2. **Lock joint 1 instead.** At (6.21), compute the physical and the published
#    locked-joint indices of joint 1 from the scalar forms of §2.4 (|det J_A| / det H_AA and
#    |det J_A| h₁₁ / det H) and their ratio h₁₁ (H⁻¹)₁₁. Confirm the physical one with `aba`
#    on the reduced model.
# 3. **Heavier links.** Double the mass of every link (20 kg rods). By what factor do d and
#    the locked and free indices change, and what happens to ρ? Reason from d = w(J H⁻¹)
#    first.

# %% [markdown]
# ### Solutions

# %% tags=["hide-cell"] jupyter={"source_hidden": true, "outputs_hidden": true}
# 1. (H n_J)_1 = 5 sqrt(3) (6.25), so d^u_1 = 5 sqrt(3) / det H
du1 = report.failure(free=["joint1"]).dynamic_free
assert du1 is not None
print("d^u_1 =", du1, " 5 sqrt3 / det H =", 5 * s3 / detH_closed_form(0.0, math.radians(60)))
assert math.isclose(du1, 5 * s3 / detH_closed_form(0.0, math.radians(60)), rel_tol=1e-9)

# 2. locking joint 1 leaves columns 2, 3: physical |det J_A| / det H_AA, published
#    |det J_A| h11 / det H; aba on the reduced model measures the physical one
f1 = report.failure(locked=["joint1"])
detJA1, HAA1 = abs(np.linalg.det(J[:, 1:])), H[1:, 1:]
print("physical", f1.dynamic_locked, " published", f1.dynamic_locked_published)
assert f1.dynamic_locked is not None and f1.dynamic_locked_published is not None
assert math.isclose(f1.dynamic_locked, detJA1 / np.linalg.det(HAA1), rel_tol=1e-9)
assert math.isclose(f1.dynamic_locked_published, detJA1 * H[0, 0] / np.linalg.det(H), rel_tol=1e-9)
assert math.isclose(
    f1.dynamic_locked_published / f1.dynamic_locked, H[0, 0] * Hinv[0, 0], rel_tol=1e-9
)
lock1 = arm.locked(["joint1"], q621)
m1, d1 = lock1.model, lock1.model.createData()
q1, v1 = lock1.to_pinocchio(lock1.q_ref), np.zeros(lock1.model.nv)
J1 = lock1.jacobian(lock1.q_ref, "vx,vy")
M1 = np.column_stack([J1 @ pin.aba(m1, d1, q1, v1, e) for e in np.eye(2)])
assert math.isclose(abs(np.linalg.det(M1)), f1.dynamic_locked, rel_tol=1e-9)

# 3. H doubles, so J H^-1 halves: w of a 2-row matrix scales by (1/2)^2 = 1/4; rho is kinematic
heavy = ftpin.Arm.from_urdf(planar_urdf(mass=20.0), tip="tool")
rep_heavy = ftpin.analyze(heavy, q621, task="vx,vy", failures=1)
print("d:", report.dynamic_manipulability, "->", rep_heavy.dynamic_manipulability)
pairs = [
    (report.dynamic_manipulability, rep_heavy.dynamic_manipulability),
    (f1.dynamic_locked, rep_heavy.failure(locked=["joint1"]).dynamic_locked),
    (du1, rep_heavy.failure(free=["joint1"]).dynamic_free),
]
for light, heavy_value in pairs:
    assert light is not None and heavy_value is not None
    assert math.isclose(heavy_value, light / 4, rel_tol=1e-9)
rho1_light = f1.relative_manipulability
rho1_heavy = rep_heavy.failure(locked=["joint1"]).relative_manipulability
assert rho1_light is not None and rho1_heavy is not None
assert math.isclose(rho1_heavy, rho1_light, rel_tol=1e-12)
