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
# # 10 · Capstone: from a task to a fault-tolerant arm and a checked motion
#
# The tutorials taught the pieces one at a time: local measures (1–3), designs with equal or
# optimal fault tolerance (4–6), the failure-tolerant workspace (7), motions that survive a
# lock (8) and the physics of the failure itself (9). Here they are used together, the way a
# designer would, on one job:
#
# > **A planar arm must lay a straight seam about a metre long. Any one of its joints may lock
# > during the work (its brake holds it), and the seam must still be finished.**
#
# **After this capstone you can**
#
# 1. turn the task into a design target: task rows, failures, the bound (4.37), the condition
#    for equal fault tolerance;
# 2. design the arm's joint lines, build the family of arms they define, and rank it by the
#    failure-tolerant workspace with each member's optimal artificial limits;
# 3. place the seam inside the chosen arm's FTW, plan the motion, and check it at every
#    instant (`ftpin.motion.check_trajectory`);
# 4. hold every number to a second method: closed forms, the sampled workspace method, and
#    the post-failure annuli computed from Pinocchio's joint positions.
#
# Running it takes about a minute and a half of CPU (most of it the six optimal-limit searches).
# It writes nothing to disk.

# %%
import math

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap
from planar import draw_arm, draw_ranking, joint_points

import ftpin
from ftpin import indices as ix
from ftpin.design import structure_family
from ftpin.motion import ToolPath, check_trajectory, plan_trajectory
from ftpin.motion.survival import NOT_SURVIVABLE, SURVIVABLE
from ftpin.workspace import (
    completion_probability,
    failure_tolerant_workspace,
    family_arms,
    rank_by_workspace,
)

np.set_printoptions(precision=4, suppress=True)
task = ftpin.Task.parse("vx,vy")  # m = 2: the seam lies in the plane
m, n, f = 2, 3, 1  # three revolute joints, any one may lock
print("bound (4.37) on the worst single-failure rho:", ix.worst_case_bound(n, m, f))

# %% [markdown]
# ## 10.1 The design target
#
# Two task rows and three joints leave r = n − m = 1 degree of redundancy, enough for one
# failure. By (4.36) the squared single-failure indices sum to r = 1, so the best worst case
# is 1/√3, reached when all three are equal (notebooks 1 and 4). For r = 1 the null space of
# J is one vector ν and ρᵢ = |νᵢ| / ‖ν‖ (4.33): **equal fault tolerance means |ν₁| = |ν₂| =
# |ν₃|.**
#
# A revolute joint about z through the point pᵢ moves a tool point at the origin with velocity
# z × (0 − pᵢ), so the columns of J are (p_{i,y}, −p_{i,x}), and J ν = 0 with
# ν = (1, −1, 1) means **p₁ − p₂ + p₃ = 0**. The designer picks where the first two joint
# axes stand; the third follows. As spatial lines (moment m = p × z, direction z) they are
# the (6, 3) Jacobian ftpin's design tools take (docs/theory.md §5).

# %%
z = np.array([0.0, 0.0, 1.0])
p1, p2 = np.array([-1.5, 0.0, 0.0]), np.array([-1.0, -0.6, 0.0])
feet = np.array([p1, p2, p2 - p1])  # p1 - p2 + p3 = 0
J_design = np.vstack([np.cross(feet, z).T, np.tile(z, (3, 1)).T])  # (6, 3): (m; z) per joint
rho = ix.relative_manipulabilities(J_design[:2], 1)
nu = np.cross(J_design[0], J_design[1])  # the null vector of a 2 x 3 matrix: its rows' cross
print("rho_i by ftpin:", rho, "  |nu_i| / |nu| by hand:", np.abs(nu) / np.linalg.norm(nu))

# %% [markdown]
# ## 10.2 One design, six arms
#
# The three lines can be joined into a chain in 3! = 6 orders (notebook 6, §5.4): the same J
# up to a column permutation, so the same local fault tolerance at the design posture, but
# different link lengths and so different arms. `structure_family` groups the orderings,
# `family_arms` turns each into a DH table and a URDF; we measure each URDF in Pinocchio.

# %%
members = family_arms(J_design, structure_family(J_design))
arms = [ftpin.Arm.from_urdf(mb.urdf) for mb in members]
rho_members = [
    ix.relative_manipulabilities(a.jacobian(np.array(mb.table.q_nominal), task=task), 1)
    for a, mb in zip(arms, members, strict=True)
]
for mb, rho_mb in zip(members, rho_members, strict=True):
    lengths = np.abs(mb.table.a)
    print(f"order {mb.permutation}: links {lengths.round(3)} m, rho at the design posture {rho_mb}")

# %% [markdown]
# ## 10.3 Ranking the family by its workspace
#
# Locally the six are identical; globally they are not (notebook 7, §7.6). Each arm gets its
# own optimal artificial limits (a small search: 6 starts, one polish, 8 cm cells, polar
# quadrature; docs/theory.md §7.6) and is ranked by its FTW. As a second method, the
# general (sampled) method evaluates each arm's FTW with the same limits: it must agree
# within its boundary band.

# %%
ranking = rank_by_workspace(
    [mb.urdf for mb in members], "optimal", task=task, resolution=0.08, starts=6
)
checks = {
    r.index: failure_tolerant_workspace(
        arms[r.index], r.limits, task=task, resolution=0.08, method="sampled", progress=False
    )
    for r in ranking
}
for r in ranking:
    sampled = checks[r.index]
    print(
        f"{r.rank}. order {members[r.index].permutation}: FTW {r.measure:.2f} m^2 "
        f"({100 * r.share:.0f} % of W {r.w_measure:.1f} m^2); sampled {sampled.ftw_measure:.2f} "
        f"± {sampled.band:.2f}; limits {r.limits.describe()}"
    )

fig, ax = plt.subplots(figsize=(7.5, 3.4))
draw_ranking(
    ax,
    [str(members[r.index].permutation) for r in ranking],
    [r.measure for r in ranking],
    [checks[r.index].ftw_measure for r in ranking],
    [checks[r.index].band for r in ranking],
    "one local fault tolerance, six failure-tolerant workspaces (optimal limits each)",
)
plt.tight_layout()
plt.show()

# %% [markdown]
# ## 10.4 The seam inside the chosen arm's FTW
#
# We build the winner, with its optimal limits A. A seam whose every point lies in the FTW
# stays reachable whichever joint locks at whatever angle of A. We look for a straight seam
# of about a metre through the *interior* cells of the FTW (on 4 cm cells, away from its
# boundary band), starting at a posture inside A.

# %%
best = ranking[0]
arm = arms[best.index]
A = best.limits
ws = failure_tolerant_workspace(arm, A, task=task, resolution=0.04)
interior = ws.ftw & ~ws.grid.boundary(ws.ftw)
print(ws.summary())


def in_interior(points):
    """Whether every (x, y) point [m] falls in an interior FTW cell."""
    idx = ws.grid.index(np.column_stack([points, np.zeros(len(points))]))
    return bool(np.all((idx >= 0) & interior[np.clip(idx, 0, None)]))


rng = np.random.default_rng(3)
lo, hi = np.array(A.lower), np.array(A.upper)
Q = lo + (hi - lo) * (0.2 + 0.6 * rng.uniform(size=(4000, 3)))  # postures well inside A
tips = np.array([joint_points(arm, q)[-1] for q in Q])
start = next(k for k in range(len(Q)) if in_interior(tips[k : k + 1]))
q0, a = Q[start], tips[start]
S = 60
s = np.linspace(0.0, 1.0, S)
t = 6.0 * s  # [s]


def seam(b):
    """The straight tool path from a to b [m], S samples over 6 s."""
    P = np.zeros((S, 3))
    P[:, :2] = a + s[:, None] * (b - a)
    return P, ToolPath(t, P, np.broadcast_to(np.eye(3), (S, 3, 3)).copy(), task)


# candidate ends: interior FTW cells 1.0-1.2 m away whose seam stays in the interior; the
# first whose planned motion stays inside A is kept (at most eight plans)
ends = ws.grid.centres(np.flatnonzero(interior))
ends = ends[rng.permutation(len(ends))]
tries = 0
for b in ends:
    P, path = seam(b)
    if not (1.0 <= np.linalg.norm(b - a) <= 1.2 and in_interior(P[:, :2])):
        continue
    plan = plan_trajectory(arm, path, q0, check=False)
    motion = plan.planned.trajectory
    assert motion is not None
    within_A = np.all((motion.q >= lo - 1e-9) & (motion.q <= hi + 1e-9), axis=1)
    tries += 1
    if within_A.all() or tries == 8:
        break
assert motion is not None
seam_length = float(np.linalg.norm(P[-1] - P[0]))
print(f"seam from {P[0, :2].round(3)} to {P[-1, :2].round(3)} m, {seam_length:.3f} m long")
print(
    f"{tries} seams planned; the kept one's motion is inside A at {within_A.sum()} of {S} samples"
)

# %% [markdown]
# ## 10.5 The motion, checked at every instant
#
# `plan_trajectory` (run above for the candidate seams) follows the seam and spends the one
# degree of redundancy on the worst-case relative manipulability (notebook 8); it does not
# know the artificial limits, which is why we kept a seam whose motion stays inside A. Now
# `check_trajectory` locks each joint at each of the 60 instants and tries to finish the
# seam with the other two.
#
# The second method is the closed form of notebook 8, for any link lengths: with joint k
# locked the arm is a 2R whose base is the first healthy joint and whose two links run, rigid,
# from it to the second healthy joint and from there to the tool. Pinocchio's joint positions
# at the instant of the lock give the base and the two lengths, so the post-failure workspace
# is an annulus, and the lock is survivable exactly when every later seam point is strictly
# inside it.

# %%
check = check_trajectory(arm, motion, task=task, progress=False)
print(check.summary())


def annulus_margin(q, later, k):
    """Signed distance [m] of the points ``later`` inside the open annulus left when joint k
    locks at posture q (positive: all inside)."""
    pts = joint_points(arm, q)  # joint 1, joint 2, joint 3, tool
    healthy = [j for j in range(3) if j != k]
    base, mid, tool = pts[healthy[0]], pts[healthy[1]], pts[3]
    l_a, l_b = np.linalg.norm(mid - base), np.linalg.norm(tool - mid)
    d = np.linalg.norm(later - base, axis=1)
    return float(np.min(np.minimum(d - abs(l_a - l_b), l_a + l_b - d)))


compared = 0
for k in range(3):
    for j, i in enumerate(check.instants):
        if i == S - 1:
            continue  # nothing is left to do after the last sample
        margin = annulus_margin(motion.q[i], P[i + 1 :, :2], k)
        if abs(margin) > 1e-3:
            compared += 1
            expected = SURVIVABLE if margin > 0 else NOT_SURVIVABLE
            assert check.status[k, j] == expected, (k, i, margin)
print(f"{compared} of {3 * (S - 1)} entries compared with the annuli: all agree")

fig, ax = plt.subplots(1, 2, figsize=(12, 4.6))
g = ws.grid
x, y, h = g.coordinates(0), g.coordinates(1), g.resolution
img = np.where(ws.ftw, 2, np.where(ws.w, 1, 0)).reshape(g.shape)
ext = (x[0] - h / 2, x[-1] + h / 2, y[0] - h / 2, y[-1] + h / 2)
cmap = ListedColormap(["white", "#c8d7e6", "#2e8b57"])
ax[0].imshow(img.T, origin="lower", extent=ext, cmap=cmap, vmin=0, vmax=2)
ax[0].plot(P[:, 0], P[:, 1], "r-", lw=3, label="the seam")
draw_arm(ax[0], arm, motion.q[0], label="start posture")
ax[0].plot([], [], color="#c8d7e6", lw=6, label="W")
ax[0].plot([], [], color="#2e8b57", lw=6, label="FTW")
ax[0].legend(loc="upper right", fontsize=8)
ax[0].set_title("the chosen arm, its FTW and the seam", fontsize=10)
status_colours = ListedColormap(["#2ca02c", "#d62728", "#bbbbbb"])
ax[1].pcolormesh(
    t, np.arange(3), check.status, cmap=status_colours, vmin=-0.5, vmax=2.5, shading="nearest"
)
ax[1].set_yticks(range(3), [f"{j} locks" for j in arm.joint_names])
ax[1].set_xlabel("instant of the lock t_i [s]")
ax[1].set_title("check_trajectory: green survivable, red not survivable", fontsize=10)
plt.tight_layout()
plt.show()

# %% [markdown]
# The FTW makes a promise: at every instant where the motion is inside A, a lock of any
# joint leaves every seam point reachable, and since each post-failure workspace here is an
# annulus the seam can be followed within it. The check keeps that promise at every such
# instant, and the annuli agree with it entry by entry. The design, the ranking and the
# motion check tell one consistent story.
#
# What is left for the real arm is physics (tutorial 9): the torque its brakes must hold
# under gravity, and what happens to the arm in the instant a joint locks while moving.
#
# ## Summary
#
# * Task → target: two task rows, three joints, one failure: the bound 1/√3, reached when the
#   null vector has equal components, here p₁ − p₂ + p₃ = 0 for the joint axes.
# * One design gives a family of arms; their FTWs with their own optimal limits rank them.
# * Put the work inside the FTW, plan the motion inside the artificial limits, check it at
#   every instant: the FTW's promise holds, and the closed-form annuli agree.
#
# ### Checks

# %%
bound = 1 / math.sqrt(3)
# 10.1: the design is equally fault tolerant, by ftpin and by the null vector by hand
assert math.isclose(ix.worst_case_bound(n, m, f), bound)
assert np.allclose(rho, bound, atol=1e-12) and np.allclose(np.abs(nu), np.abs(nu[0]))
# 10.2: six arms, each measured in Pinocchio with the designed indices
assert len(members) == 6 and all(np.allclose(x, bound, atol=1e-9) for x in rho_members)
# 10.3: sorted by FTW; each exact FTW within the sampled method's band of its own evaluation
measures = [r.measure for r in ranking]
assert [r.rank for r in ranking] == list(range(1, 7)) and measures == sorted(measures)[::-1]
for r in ranking:
    assert abs(checks[r.index].ftw_measure - r.measure) <= checks[r.index].band
assert measures[0] > 1.5 * measures[-1]  # the order of the joints matters
# 10.4: the seam is a metre or more long and lies in the FTW's interior
assert seam_length >= 1.0 and in_interior(P[:, :2])
# 10.5: the planned motion follows the seam; the annuli agree with every entry they decide
#       (asserted entry by entry above); wherever the motion is inside A, every lock survives
assert plan.planned.max_error <= 1e-6 and compared >= 0.9 * 3 * (S - 1)
inside = within_A[check.instants] & (check.instants < S - 1)
assert inside.sum() >= S // 2 and np.all(check.status[:, inside] == SURVIVABLE)
print("capstone: all checks passed")

# %% [markdown]
# ## Exercises
#
# Solutions in the collapsed cells below, each checked against a closed form.
#
# 1. **Break the design.** Move the third joint axis 10 cm along x (p₃ → p₃ + (0.1, 0, 0)).
#    Compute the null vector by hand (the cross product of J's two rows) and from it the
#    three ρᵢ; compare with ftpin. Which joint is now the weakest?
# 2. **The chance of finishing the seam.** Every joint fails during the job with probability
#    p = 0.02 and at most one failure is tolerated. Every seam point is in the FTW, so what is
#    the probability that the seam is finished? Compare with `completion_probability` on the
#    seam's cells.

# %% [markdown]
# ### Solutions

# %% tags=["hide-cell"] jupyter={"source_hidden": true, "outputs_hidden": true}
# 1. rho_i = |nu_i| / |nu| with nu = row1 x row2 of the 2 x 3 Jacobian
feet_b = feet + np.array([[0, 0, 0], [0, 0, 0], [0.1, 0, 0]])
J_b = np.cross(feet_b, z).T[:2]
nu_b = np.cross(J_b[0], J_b[1])
rho_b = ix.relative_manipulabilities(J_b, 1)
print("ftpin:", rho_b, " by hand:", np.abs(nu_b) / np.linalg.norm(nu_b))
assert np.allclose(rho_b, np.abs(nu_b) / np.linalg.norm(nu_b), atol=1e-12)
assert rho_b.min() < bound and math.isclose(float(np.sum(rho_b**2)), 1.0)  # (4.36)

# %% tags=["hide-cell"] jupyter={"source_hidden": true, "outputs_hidden": true}
# 2. no failure, or one tolerated failure of any of three joints: (1-p)^3 + 3 p (1-p)^2
p = 0.02
expected_p = (1 - p) ** 3 + 3 * p * (1 - p) ** 2
cmap_p = completion_probability(ws, p)
cells = ws.grid.index(P)
print(
    f"P(seam finished) = {expected_p:.6f}; ftpin on the seam's cells: "
    f"{cmap_p.probability[cells].min():.6f} .. {cmap_p.probability[cells].max():.6f}"
)
assert np.all(cells >= 0) and ws.ftw[cells].all()  # every seam point is in the FTW
assert np.allclose(cmap_p.probability[cells], expected_p, atol=1e-12)
assert math.isclose(cmap_p.minimum, (1 - p) ** 3, abs_tol=1e-12)  # W outside every tolerant set
