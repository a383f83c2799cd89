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
# # 5 · The optimally fault-tolerant wrist (dissertation chapter 7)
#
# A spherical wrist orients a tool: its joint axes all pass through one point, so the
# linear rows of its Jacobian vanish and only the 3 × n **orientational** Jacobian matters,
# whose columns are the unit joint axes. Three joints orient a tool but a single failure
# leaves two; a fourth joint gives r = 1 and the chance to survive any single failure.
# This notebook teaches
#
# 1. why the best 4-joint wrist has every ρᵢ = 1/2, and what that means geometrically
#    (the axes sum to zero) (7.1)–(7.5);
# 2. the closed-form family of such wrists in two angles (α, β) (7.6)–(7.11), its
#    closed-form SVD (7.12)–(7.15) and its singular members;
# 3. that the best pre-failure dexterity, w = 8√3/9, is reached exactly at isotropy, and
#    every isotropic wrist is optimally fault tolerant (§7.4);
# 4. a common wrist that can never be equally fault tolerant, (7.17)–(7.18);
# 5. the DH table, a URDF measured in Pinocchio, and a view of the wrist with each joint
#    failed; and the 6-joint wrist (7.19).
#
# Reading time about 15 minutes.

# %%
import math
import tempfile
import warnings
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from IPython.display import display

import ftpin
from ftpin import indices as ix
from ftpin.design import (
    DHTable,
    isotropic_wrist_angles,
    six_joint_wrist,
    wrist_dh,
    wrist_jacobian,
    wrist_svd,
)
from ftpin.viz import FailureScene

np.set_printoptions(precision=4, suppress=True)
tmp = tempfile.TemporaryDirectory(prefix="ftpin_nb05_")  # deleted when the kernel ends
workdir = Path(tmp.name)


# %% [markdown]
# ## 5.1 The target: ρᵢ = 1/2
#
# With one degree of redundancy, ρᵢ = |n̂ᵢ| (7.1) and the unit null vector has
# Σ ρᵢ² = 1 (7.2), so min ρᵢ ≤ 1/√n = 1/2 for n = 4, with equality exactly when every
# component has magnitude 1/2. Flipping the sign of a column (reversing a joint axis) does
# not change the arm, so we may take n̂ = (1, 1, 1, 1)/2 (7.5): **an optimally fault-tolerant
# 3 × 4 orientational Jacobian has four unit columns that sum to zero.**
#
# ## 5.2 All of them, in two angles
#
# Take J₁ = e_z (7.6) and J₂ at the twist α from it (7.7), J₂ = (0, −sin α, cos α). Their sum
# is 2cos(α/2) k̂ with k̂ = (0, −sin(α/2), cos(α/2)) (7.8)–(7.9). For J₃ + J₄ to cancel it,
# J₃ and J₄ must also make the angle α and have bisector −k̂: they are −J₁ and −J₂ turned by
# any angle β about k̂ (7.10). The notebook builds them that way, by the rotation, and
# compares with the closed form (7.11) that ftpin implements:


# %%
def rot_about(k, angle):
    # Rodrigues: rotation by `angle` about the unit vector k
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def wrist_by_construction(alpha, beta):
    J1 = np.array([0.0, 0.0, 1.0])  # (7.6)
    J2 = np.array([0.0, -math.sin(alpha), math.cos(alpha)])  # (7.7)
    k = np.array([0.0, -math.sin(alpha / 2), math.cos(alpha / 2)])  # (7.9)
    R = rot_about(k, beta)  # (7.10)
    return np.column_stack([J1, J2, -R @ J1, -R @ J2])


a120 = math.radians(120.0)
J_c = wrist_by_construction(a120, a120)
J_f = wrist_jacobian(120.0, 120.0, degrees=True)
s3 = math.sqrt(3.0)
J716 = np.array(
    [[0, 0, 3 / 4, -3 / 4], [0, -s3 / 2, 3 * s3 / 8, s3 / 8], [1, -1 / 2, 1 / 8, -5 / 8]]
)
print("construction:\n", J_c)
print(
    "(7.11) in ftpin == construction:",
    np.allclose(J_f, J_c),
    "  == (7.16):",
    np.allclose(J_c, J716),
)
print("column norms:", np.linalg.norm(J_c, axis=0), "  sum of columns:", J_c.sum(axis=1))
print("rho_i:", ix.relative_manipulabilities(J_c, 1))

# %% [markdown]
# ## 5.3 The closed-form SVD and the singular wrists
#
# Because of its symmetry the family has a closed-form SVD (7.12)–(7.15):
# U = R_x(α/2) R_z(β/2), Σ = diag(2 sin(α/2) sin(β/2), 2 sin(α/2) cos(β/2), 2 cos(α/2)), and
# V the 4 × 4 Hadamard-like matrix whose last column is (1, 1, 1, 1)/2. Hence
#
# w(J) = σ₁σ₂σ₃ = 2 sin(α/2) sin α sin β,
#
# and every locked joint leaves wᵢ = sin(α/2) sin α sin β = w/2. The wrist is singular
# exactly when α or β is 0 or 180° (for α = 0, J₁ = J₂; for α = 180°, J₂ = −J₁; for β = 0
# or 180°, (J₃, J₄) = (−J₁, −J₂) or (−J₂, −J₁)). At α = β = 120° the singular values are
# 3/2, 1, √3/2 and w = 3√3/4 (7.16).

# %%
svd = wrist_svd(120.0, 120.0, degrees=True)
print("U Sigma V1^T == J:", np.allclose(svd.U @ np.diag(svd.sigma) @ svd.V[:, :3].T, J_c))
print("singular values: closed form", svd.singular_values, "  numpy", ix.singular_values(J_c))
print(
    "w =",
    ix.manipulability(J_c),
    "  2 sin(a/2) sin a sin b =",
    2 * math.sin(a120 / 2) * math.sin(a120) ** 2,
    "  3 sqrt3 / 4 =",
    3 * s3 / 4,
)

deg = np.linspace(0.0, 180.0, 91)
A, B = np.meshgrid(np.radians(deg), np.radians(deg), indexing="ij")
Js = np.stack([[wrist_by_construction(a, b) for b in np.radians(deg)] for a in np.radians(deg)])
w_map = ix.manipulability(Js)
rho_map = ix.worst_case(Js, 1).value

# %% [markdown]
# ## 5.4 The best wrist before any failure: isotropy
#
# Which member has the largest w? The columns are unit vectors, so ‖J‖²_F = σ₁² + σ₂² + σ₃² = 4
# for *every* 3 × 4 orientational Jacobian. Maximising σ₁σ₂σ₃ under that constraint
# (arithmetic–geometric mean) gives σ₁ = σ₂ = σ₃ = 2/√3: **w ≤ 8√3/9 ≈ 1.5396, with equality
# exactly at isotropy**. In the family that is tan(α/2) = √2 and β = 90°, i.e. α ≈ 109.47°.
# Conversely every isotropic 3 × 4 orientational Jacobian J = (2/√3) V₁ᵀ is optimally fault
# tolerant: its unit columns force every row of V₁ to have norm √3/2; the rows of the
# orthogonal V = [V₁ V₂] have unit norm, so |n̂ᵢ| = |V₂ᵢ| = 1/2. (7.16) has w = 1.299, 84 %
# of the maximum.

# %%
a_iso, b_iso = isotropic_wrist_angles()
J_iso = wrist_by_construction(a_iso, b_iso)
print(
    f"isotropic wrist: alpha = {math.degrees(a_iso):.2f} deg, "
    f"beta = {math.degrees(b_iso):.1f} deg, J J^T = \n{J_iso @ J_iso.T}\n "
    f"w = {ix.manipulability(J_iso):.6f}, 8 sqrt3/9 = {8 * s3 / 9:.6f}"
)

# any 3 x 4 with unit columns: w never exceeds 8 sqrt(3)/9 (random sample)
rng = np.random.default_rng(0)
R = rng.standard_normal((20_000, 3, 4))
R /= np.linalg.norm(R, axis=1, keepdims=True)
w_random = ix.manipulability(R)
print("largest w of 20 000 random unit-column 3 x 4 Jacobians:", w_random.max())

fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
cs = axes[0].contourf(deg, deg, w_map.T, levels=24, cmap="viridis")
fig.colorbar(cs, ax=axes[0], label=r"$w = 2 \sin(\alpha/2) \sin\alpha \sin\beta$ [1]")
axes[0].plot(math.degrees(a_iso), 90, "w*", ms=16, label="isotropic: w = 8 sqrt3/9")
axes[0].plot(120, 120, "r^", ms=10, label="(7.16): w = 3 sqrt3/4")
axes[0].legend(loc="lower center", fontsize=8)
axes[0].set_xlabel(r"$\alpha$ [deg]")
axes[0].set_ylabel(r"$\beta$ [deg]")
axes[0].set_title("Manipulability of the optimal wrist family (7.11)", fontsize=10)
axes[1].hist(w_random, bins=80, color="tab:gray")
axes[1].axvline(8 * s3 / 9, color="tab:red", ls="--", label="8 sqrt3 / 9")
axes[1].set_xlabel("w of random unit-column 3 x 4 Jacobians [1]")
axes[1].set_ylabel("Jacobians")
axes[1].legend()
plt.show()

# %% [markdown]
# ## 5.5 A wrist that can never be equally fault tolerant (7.17)–(7.18)
#
# Not every 4-joint wrist with |α₁| = |α₃| has an optimal configuration. Take the common
# design with all three twists 90°. We write it as a DH table (`ftpin.DHTable.standard`),
# emit a URDF (`ftpin.urdf.write`, which also writes an SRDF with the nominal posture) and
# let Pinocchio compute its Jacobian; the dissertation's closed form (7.17) and its canonical
# null vector (7.18) n_J = (s₃, −s₂c₃, c₂s₃, −s₂) must agree. Equal magnitudes of the four
# components would need c₂ = ±1 (from components 1 and 3) and then s₂ = 0 kills components 2 and 4:
# impossible. The map of min ρᵢ over (θ₂, θ₃) stays below 1/2 everywhere. It *approaches*
# 1/2 only on the way into the singular postures θ₂ = 180°, θ₃ ∈ {0°, 180°} (there n_J → 0
# with its four components shrinking at the same rate): the closer ρ gets to 1/2, the
# smaller w, so the dissertation's remark that J(1, 1, 1, 1)ᵀ = 0 at θ₂ = 180°, θ₃ = 0 describes a
# singularity, not a fault-tolerant posture.

# %%
t90 = DHTable.standard(
    alpha=[90, 90, 90, 0], a=[0] * 4, theta=[0] * 4, d=[0] * 4, degrees=True, name="wrist_90_90_90"
)
urdf90, _ = ftpin.urdf.write(t90, workdir / "wrist_90_90_90.urdf")
w90 = ftpin.Arm.from_urdf(urdf90)

g = np.radians(np.linspace(-180.0, 180.0, 91))
T2, T3 = np.meshgrid(g, g, indexing="ij")
Q90 = np.stack([np.full(T2.size, 0.3), T2.ravel(), T3.ravel(), np.zeros(T2.size)], axis=1)
J90 = w90.jacobian(Q90, "orientation")
s2, c2, s3_, c3 = np.sin(Q90[:, 1]), np.cos(Q90[:, 1]), np.sin(Q90[:, 2]), np.cos(Q90[:, 2])
n718 = np.stack([s3_, -s2 * c3, c2 * s3_, -s2], axis=-1)
print("max |J n_J| over the grid (7.18):", np.abs(np.einsum("kij,kj->ki", J90, n718)).max())
rho90 = ix.worst_case(J90, 1).value.reshape(T2.shape)
print("largest min_i rho_i over the grid:", np.nanmax(rho90), "(< 1/2)")

w90_map = ix.manipulability(J90).reshape(T2.shape)
near = {
    e: w90.jacobian(np.radians([0.3, 180 - e, 180 - e, 0.0]), "orientation")
    for e in (10.0, 1.0, 0.1)
}
for e, Jn in near.items():
    rho_n, w_n = ix.worst_case(Jn, 1).value, ix.manipulability(Jn)
    print(f"theta2 = theta3 = 180 - {e:4}: min rho = {rho_n:.7f}, w = {w_n:.5f}")

fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
cs = axes[0].contourf(np.degrees(g), np.degrees(g), rho90.T, levels=20, cmap="viridis", vmax=0.5)
fig.colorbar(cs, ax=axes[0], label=r"$\min_i \rho_i$ [1]")
axes[0].set_xlabel(r"$\theta_2$ [deg]")
axes[0].set_ylabel(r"$\theta_3$ [deg]")
axes[0].set_title("90-90-90 wrist: never optimally fault tolerant", fontsize=10)
axes[1].scatter(w90_map.ravel(), rho90.ravel(), s=3, alpha=0.4)
axes[1].axhline(0.5, color="tab:red", ls="--")
axes[1].set_xlabel("manipulability w [1]")
axes[1].set_ylabel(r"$\min_i \rho_i$ [1]")
axes[1].set_title("rho near 1/2 only where w is near 0", fontsize=10)
plt.show()

# %% [markdown]
# ## 5.6 The DH table of the optimal wrist, as a URDF in Pinocchio
#
# For a spherical wrist a = d = 0 and the table holds only the twists and the joint angles
# of the design configuration. The twists follow from consecutive axes: 120°, 128.68°, 120°
# for (7.16), as in the dissertation's Table 7.1 (which prints α₃ = −120° with a different
# choice of the x axes; its θ column does not reproduce (7.16) under standard DH,
# docs/theory.md §8.6: ftpin's θ does, as Pinocchio confirms). The URDF is checked like every
# design: its Jacobian at the nominal configuration (from the SRDF) is (7.16), its position
# rows vanish (all axes meet at the tool point), and every ρᵢ is 1/2.

# %%
table = wrist_dh(120.0, 120.0, degrees=True)
print(table)
urdf4, srdf4 = ftpin.urdf.write(table, workdir / "wrist4.urdf")
w4 = ftpin.Arm.from_urdf(urdf4)
J4 = w4.jacobian(w4.q_ref, "orientation")
print("Pinocchio at q_nominal:\n", J4)
print(
    "position rows:",
    np.abs(w4.jacobian(w4.q_ref, "position")).max(),
    "| rho_i:",
    ix.relative_manipulabilities(J4, 1),
)
rep4 = ftpin.analyze(w4, task="orientation", failures=1)
print(rep4)

# %% [markdown]
# Each joint failed in turn: the red ring marks the locked joint, the ellipsoids are the
# *rotational* velocity ellipsoids (angular velocities per unit joint speed) before (blue)
# and after (purple) the failure. All four failures leave the same dexterity, w/2.

# %%
scenes = []
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    for j in w4.joint_names:
        scenes.append(
            FailureScene(
                w4, w4.q_ref, locked=[j], task="orientation", rotational=True, animate=False
            )
        )
for sc in scenes:
    print(sc.title)
    display(sc.show(mode="inline"))

# %% [markdown]
# ## 5.7 Six joints: two failures (7.19)
#
# The 3 × 6 orientational Jacobian of chapter 5 (the six diagonals of an icosahedron as joint
# axes) is isotropic (J Jᵀ = 2I, the largest w for unit columns) *and* equally fault
# tolerant to any two failures: ρᵢ = 1/√2, ρᵢⱼ = 1/√5. The dissertation's (7.19), rounded to four
# decimals, and ftpin's exact `six_joint_wrist`:

# %%
J719 = np.array(
    [
        [0, -0.8910, 0.7671, -0.3502, -0.2005, 0.6746],
        [0, 0.0788, 0.4600, -0.8231, 0.8717, -0.5873],
        [1, -0.4472, -0.4472, -0.4472, -0.4472, -0.4472],
    ]
)
J6 = six_joint_wrist(math.atan2(0.0788, -0.8910))
for name, M in (("(7.19)", J719), ("exact", J6)):
    r1, r2 = ix.relative_manipulabilities(M, 1), ix.relative_manipulabilities(M, 2)
    print(
        f"{name:7s} J J^T = {np.round(M @ M.T, 4).tolist()}   "
        f"rho_i in [{r1.min():.4f}, {r1.max():.4f}]   rho_ij in [{r2.min():.4f}, {r2.max():.4f}]"
    )
print("max |exact - (7.19)| =", np.abs(J6 - J719).max())

# %% [markdown]
# ## Summary
#
# * With r = 1 the optimum is ρᵢ = 1/√n; for a 4-joint wrist, unit axes summing to zero.
# * The optimal wrists form a two-angle family (7.11) with a closed-form SVD; α or β at 0 or
#   180° is singular; α = 2 atan √2, β = 90° is isotropic and has the largest w = 8√3/9.
# * The 90-90-90 wrist has no optimally fault-tolerant configuration.
# * Six axes along the icosahedron's diagonals tolerate any two failures.
#
# ### Checks

# %%
# --- (7.11) == the geometric construction (7.6)-(7.10) == (7.16) at alpha = beta = 120 deg
assert np.allclose(J_c, J716, atol=1e-12) and np.allclose(J_f, J_c, atol=1e-12)
for a_deg, b_deg in ((35.0, 70.0), (150.0, 20.0), (100.0, 160.0)):
    assert np.allclose(
        wrist_jacobian(a_deg, b_deg, degrees=True),
        wrist_by_construction(math.radians(a_deg), math.radians(b_deg)),
        atol=1e-12,
    )
# --- every rho_i = 1/2 over the family (nonsingular), singular on alpha, beta in {0, 180}
inner = (A > 0.05) & (A < math.pi - 0.05) & (B > 0.05) & (B < math.pi - 0.05)
assert np.allclose(rho_map[inner], 0.5, atol=1e-9)
assert np.all(w_map[0, :] == 0) and np.all(w_map[:, 0] == 0) and np.all(w_map[:, -1] == 0)
assert np.allclose(w_map, 2 * np.sin(A / 2) * np.sin(A) * np.sin(B), atol=1e-9)
# --- (7.12)-(7.16): singular values 3/2, 1, sqrt3/2 and w = 3 sqrt3/4
assert np.allclose(ix.singular_values(J_c), [1.5, 1.0, s3 / 2], atol=1e-12)
assert math.isclose(ix.manipulability(J_c), 3 * s3 / 4, rel_tol=1e-12)
# --- isotropy: w = 8 sqrt3 / 9 at (2 atan sqrt2, 90 deg), the maximum of the map and of random J
assert np.allclose(J_iso @ J_iso.T, 4 / 3 * np.eye(3), atol=1e-12)
assert math.isclose(ix.manipulability(J_iso), 8 * s3 / 9, rel_tol=1e-12)
assert w_map.max() <= 8 * s3 / 9 + 1e-12 and w_map.max() > 8 * s3 / 9 - 5e-3
assert w_random.max() <= 8 * s3 / 9 + 1e-12
# --- 90-90-90 wrist: Pinocchio's J has the dissertation's null vector (7.18); never rho = 1/2
assert np.abs(np.einsum("kij,kj->ki", J90, n718)).max() < 1e-9
assert np.nanmax(rho90) < 0.5
assert w90_map[rho90 > 0.499].max() < 0.15
e01 = near[0.1]
assert ix.worst_case(e01, 1).value > 0.49999 and ix.manipulability(e01) < 0.01
# --- Table 7.1 twists; the URDF in Pinocchio reproduces (7.16) with rho_i = 1/2
assert np.allclose(np.abs(np.degrees(table.alpha[:3])), [120.0, 128.68, 120.0], atol=0.01)
assert np.allclose(J4, J716, atol=1e-9)
assert np.abs(w4.jacobian(w4.q_ref, "position")).max() < 1e-9
assert np.allclose(ix.relative_manipulabilities(J4, 1), 0.5, atol=1e-9)
reduced4 = [rep4.failure(locked=[j]).reduced_manipulability for j in w4.joint_names]
assert np.allclose(np.array(reduced4, dtype=float), 3 * s3 / 8, rtol=1e-9)
assert [sc.locked for sc in scenes] == [(j,) for j in w4.joint_names]
# --- (7.19): isotropic, rho_i = 1/sqrt2, rho_ij = 1/sqrt5 (exact; the dissertation's
#     rounded to 1e-3)
assert np.allclose(J6 @ J6.T, 2 * np.eye(3), atol=1e-12)
assert np.allclose(ix.relative_manipulabilities(J6, 1), 1 / math.sqrt(2), atol=1e-12)
assert np.allclose(ix.relative_manipulabilities(J6, 2), 1 / math.sqrt(5), atol=1e-12)
assert np.allclose(ix.relative_manipulabilities(J719, 2), 1 / math.sqrt(5), atol=1e-3)
print("notebook 5: all checks passed")

# %% [markdown]
# ## Exercises
#
# Solutions in the collapsed cell below, each checked against a closed form.
#
# 1. **Right-angle twist.** In the family (7.11) with α = 90°, which β gives the largest w,
#    and what is it? Use w = 2 sin(α/2) sin α sin β, then check ftpin's `wrist_jacobian`.
# 2. **A five-joint wrist.** For a 3 × 5 orientational Jacobian (r = 2), what are the best
#    possible worst cases (4.37) for one and for two failures? Check that no random
#    unit-column 3 × 5 Jacobian beats them, and that Σᵢ ρᵢ² = C(2, 1) = 2 for each.
# 3. **The isotropic wrist.** The isotropic member has J Jᵀ = (4/3)I. What are its singular
#    values, its w and its ρᵢ?

# %% [markdown]
# ### Solutions

# %% tags=["hide-cell"] jupyter={"source_hidden": true, "outputs_hidden": true}
# 1. w = 2 sin 45 deg sin 90 deg sin beta = sqrt(2) sin beta: largest at beta = 90 deg, sqrt(2)
betas = np.linspace(1.0, 179.0, 179)
w_alpha90 = ix.manipulability(np.stack([wrist_jacobian(90.0, b, degrees=True) for b in betas]))
print("best beta:", betas[np.argmax(w_alpha90)], "deg, w =", w_alpha90.max())
assert betas[np.argmax(w_alpha90)] == 90.0
assert math.isclose(w_alpha90.max(), math.sqrt(2), rel_tol=1e-12)
assert np.allclose(w_alpha90, math.sqrt(2) * np.sin(np.radians(betas)), atol=1e-12)

# 2. sqrt(C(2, 1) / C(5, 1)) = sqrt(2/5) and sqrt(C(2, 2) / C(5, 2)) = sqrt(1/10)
b1, b2 = ix.worst_case_bound(5, 3, 1), ix.worst_case_bound(5, 3, 2)
print("bounds:", b1, b2)
assert math.isclose(b1, math.sqrt(2 / 5)) and math.isclose(b2, math.sqrt(1 / 10))
R5 = rng.standard_normal((5_000, 3, 5))
R5 /= np.linalg.norm(R5, axis=1, keepdims=True)
ok5 = ~ix.is_singular(R5)
assert np.nanmax(ix.worst_case(R5, 1).value) <= b1 + 1e-12
assert np.nanmax(ix.worst_case(R5, 2).value) <= b2 + 1e-12
assert np.allclose(np.sum(ix.relative_manipulabilities(R5[ok5], 1) ** 2, axis=-1), 2.0)

# 3. J J^T = (4/3) I: every singular value 2/sqrt(3), w = (2/sqrt 3)^3 = 8 sqrt(3)/9, rho_i = 1/2
print("sigma:", ix.singular_values(J_iso), " rho_i:", ix.relative_manipulabilities(J_iso, 1))
assert np.allclose(ix.singular_values(J_iso), 2 / s3, atol=1e-12)
assert math.isclose(ix.manipulability(J_iso), (2 / s3) ** 3, rel_tol=1e-12)
assert np.allclose(ix.relative_manipulabilities(J_iso, 1), 0.5, atol=1e-12)
tmp.cleanup()
