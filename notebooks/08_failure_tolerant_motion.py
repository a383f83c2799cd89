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
# # 8. Failure-tolerant motion
#
# Tutorials 1-7 asked how tolerant an arm is *at* a posture and *where* in space it is
# tolerant. An operator asks about *time*: **this is the motion I will run; if a joint locks
# at any instant of it, can the arm still finish the task? And if not, which motion of my
# redundant arm would?** (docs/theory.md §10; Lewis & Maciejewski 1997; Groom, Maciejewski &
# Balakrishnan 1999; Jamisola, Maciejewski & Roberts 2006.)
#
# **After this tutorial you can**
#
# 1. say when a lock at instant t_i is *survivable*, *not survivable* or *undecided*, and
#    check the answers of `check_trajectory` against the closed-form annuli of the planar 3R;
# 2. plan a motion along the same tool path that keeps the worst-case relative
#    manipulability high (`plan_trajectory`), and compare it side by side with the
#    pseudo-inverse motion;
# 3. watch a failure at the hardest instant and the recovery of the remaining joints in
#    MeshCat;
# 4. find the lock angles of each joint that keep the whole path reachable
#    (`safe_lock_angles`), the numbers a designer of brakes and joint limits needs.

# %% [markdown]
# ## 8.1 The question in equations
#
# A motion is samples (t_k, q_k), k = 0..S-1; its tool path is p_k = x(q_k). Joint set F
# locks at instant i: q_F stays at q_F(t_i), the other joints A move. Their tool reaches the
# **post-failure workspace** W_F(q_F(t_i)) = x({q_F(t_i)} × Φ_A), Φ the joint ranges. The
# lock is survivable when the joints A can follow the rest of the path, p_k for k > i,
# continuously and within their limits. Each entry of the check is
#
# * **survivable**: a continuation was found (Newton's method sample by sample with the
#   minimum-norm step Δq_A = J_Aᵀ (J_A J_Aᵀ)⁻¹ e, e the task error);
# * **not survivable**: proven, because a later p_k lies outside W_F, or because the joints
#   A have no redundancy, so that the continuation is unique, and it fails;
# * **undecided**: neither (a redundant remainder where the local method stopped).
#
# For the **unit planar 3R** with full-circle joints the arm left after one lock is a 2R, and
# W_F is an annulus (docs/theory.md §10.2):
#
# * joint 1 locked at θ: centre e^{iθ}, radii 0..2;
# * joint 2 locked at θ: centre 0, radii |a − 1|..a + 1 with a = |1 + e^{iθ}|;
# * joint 3 locked at θ: centre 0, radii |1 − b|..1 + b with b = |1 + e^{iθ}|.
#
# A 2R follows a path continuously on one elbow branch while the path stays strictly inside
# its annulus, so a lock at instant i is survivable **exactly** when every later tool point is
# inside the open annulus. That is the closed form we check against.

# %%
import html
import math
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import meshcat
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
from IPython.display import display
from matplotlib.colors import ListedColormap
from meshcat.animation import Animation

import ftpin
from ftpin.motion import (
    ToolPath,
    Tracker,
    measure_gradient,
    measure_values,
    plan_trajectory,
    safe_lock_angles,
)
from ftpin.motion.survival import NOT_SURVIVABLE, SURVIVABLE
from ftpin.viz import RecordingWindow, static_html

tmp = tempfile.TemporaryDirectory(prefix="ftpin_nb08_")  # deleted when the kernel ends
workdir = Path(tmp.name)  # the MeshCat page goes here
arm = ftpin.Arm.from_example("planar3r")  # unit links, full-circle joints, task vx,vy
S = 60
s = np.linspace(0.0, 1.0, S)
P = np.zeros((S, 3))
P[:, 0], P[:, 1] = 1.8 - 1.0 * s, 0.2 + 1.2 * s  # a 1.56 m straight line [m]
t = 4.0 * s  # [s]
path = ToolPath(t, P, np.broadcast_to(np.eye(3), (S, 3, 3)).copy(), ftpin.Task.parse("vx,vy"))

# the start: an elbow-up posture on the first point, link 3 pointing at 0.9 rad
phi = 0.9
w = complex(*P[0, :2]) - np.exp(1j * phi)
q2 = math.acos((abs(w) ** 2 - 2.0) / 2.0)
q1 = np.angle(w) - math.atan2(math.sin(q2), 1.0 + math.cos(q2))
q0 = np.array([q1, q2, phi - q1 - q2])
print("start [deg]:", np.degrees(q0).round(1), "tool at", arm.tip_placement(q0).translation[:2])

# %% [markdown]
# ## 8.2 Two motions along one path
#
# The **pseudo-inverse motion** follows the path with the minimum-norm joint velocity:
# nothing steers its one degree of redundancy. The **planned motion** spends it: before each
# sample it moves in the null space of the task Jacobian along d = P_N ∇μ_p, where
# P_N = I − J⁺J and μ_p = (Σ_i ρ_i^{−p})^{−1/p}, p = 40, is a smooth minimum of the relative
# manipulabilities ρ_i = √(P_N[i, i]) (tutorial 1), with
#
# $$C^{-1/p} \min_i \rho_i \le \mu_p \le \min_i \rho_i \qquad (C = 3 \text{ failure sets}),$$
#
# halving the step until μ_p grows by at least half of what its gradient predicts (Armijo's
# condition, so the motion does not zigzag about a maximum); Newton's corrections then bring
# the tool back onto the path (error ≤ 1e-6 m). `plan_trajectory` returns both motions, each
# checked at every instant.

# %%
res = plan_trajectory(arm, path, q0, measure="relative", instants=None)
print(res.summary())
planned, pinv = res.planned, res.baseline
assert planned.trajectory is not None and planned.check is not None
assert pinv.trajectory is not None and pinv.check is not None

# %%
colours = ListedColormap(["#2ca02c", "#d62728", "#bbbbbb"])
fig, ax = plt.subplots(2, 2, figsize=(11, 6.5), sharex="col")
for col, (label, m) in enumerate((("pseudo-inverse", pinv), ("planned", planned))):
    assert m.trajectory is not None and m.check is not None
    for k, name in enumerate(arm.joint_names):
        ax[0, col].plot(t, np.degrees(m.trajectory.q[:, k]), label=name)
    ax[0, col].set_ylabel("joint angle [deg]")
    share = 100 * (m.share_survivable or 0.0)
    ax[0, col].set_title(f"{label}: worst ρ {m.worst:.3f}, survivable {share:.0f} %")
    ax[0, col].legend(loc="best", fontsize=8)
    ax[1, col].pcolormesh(
        t, np.arange(3), m.check.status, cmap=colours, vmin=-0.5, vmax=2.5, shading="nearest"
    )
    ax[1, col].set_yticks(range(3), [f"{j} locks" for j in arm.joint_names])
    ax[1, col].set_xlabel("instant of the lock t_i [s]")
    ax[1, col].set_title("green survivable, red not survivable", fontsize=9)
plt.tight_layout()
plt.show()

fig, ax1 = plt.subplots(figsize=(7, 3))
ax1.plot(t, pinv.index, label="pseudo-inverse")
ax1.plot(t, planned.index, label="planned")
ax1.axhline(1 / math.sqrt(3), color="k", ls=":", label="bound (4.37) 1/√3")
ax1.set_xlabel("time t [s]")
ax1.set_ylabel("worst-case ρ [1]")
ax1.legend()
plt.tight_layout()
plt.show()

# %% [markdown]
# Both motions start at the same poor posture (ρ = 0.21). The planned one climbs to about
# 0.44 and stays there, and many more of its instants survive a lock. It does not reach the
# bound 1/√3 = 0.577 of (4.37), which postures on this path do attain: a gradient in the null
# space finds a *local* maximum of the worst case along the self-motion (the checks cell
# below shows that the null-space gradient vanishes there, and that the best posture at the
# last point, from closed-form inverse kinematics, is 1/√3).
#
# ## 8.3 Every entry against the annuli
#
# The closed form of §8.1, computed here with numpy alone, must agree with the check wherever
# the path is not within 1 mm of an annulus' boundary (there the closed form itself is
# ambiguous).


# %%
def annulus_margin(Q, i, k):
    """Signed distance [m] of the tool points after sample i inside the open annulus of joint
    k locked at Q[i, k] (positive: all inside)."""
    z = P[i + 1 :, 0] + 1j * P[i + 1 :, 1]
    if z.size == 0:
        return math.inf
    th = Q[i, k]
    if k == 0:
        d, inner, outer = np.abs(z - np.exp(1j * th)), 0.0, 2.0
    else:
        a = abs(1 + np.exp(1j * th))
        d, inner, outer = np.abs(z), abs(a - 1), a + 1
    return float(np.min(np.minimum(d - inner, outer - d)))


compared = 0
for label, m in (("pseudo-inverse", pinv), ("planned", planned)):
    assert m.trajectory is not None and m.check is not None
    for k in range(3):
        for j, i in enumerate(m.check.instants):
            margin = annulus_margin(m.trajectory.q, i, k)
            if abs(margin) > 1e-3:
                compared += 1
                expected = SURVIVABLE if margin > 0 else NOT_SURVIVABLE
                assert m.check.status[k, j] == expected, (label, k, i)
print(f"{compared} entries agree with the closed form")

# %% [markdown]
# ## 8.4 A failure at the worst instant, and the recovery
#
# Of the survivable instants, the *worst* is the one whose continuation needs the largest
# change of a joint from the planned motion: the hardest recovery
# (`TrajectoryCheck.worst_instant`). We take the failure set with the largest such change,
# run the planned motion up to that instant, lock the joint there (a red ball appears), and
# let the tracker carry the other two joints along the rest of the path. The MeshCat page is
# self-contained (no server, no network); it is also written to a temporary folder.

# %%
check = planned.check
k_lock = int(np.nanargmax(np.nanmax(check.deviation, axis=1)))  # the hardest recovery
i_lock = check.worst_instant(k_lock)
assert i_lock is not None
Qp = planned.trajectory.q
cont = Tracker(arm, path).track(Qp[i_lock], i_lock, np.arange(3) != k_lock)
change = math.degrees(float(np.max(np.abs(cont.q - Qp[i_lock:]))))
print(
    f"{arm.joint_names[k_lock]} locks at t = {t[i_lock]:.2f} s (sample {i_lock}): tracked "
    f"{cont.tracked}, largest error {cont.max_error:.1e} m, largest joint change {change:.1f} deg"
)
frames = np.vstack([Qp[:i_lock], cont.q])


def animation_page(frames, locked, lock_frame, fps=15):
    """A self-contained MeshCat page of the planar arm moving through ``frames``; a red ball
    marks joint ``locked`` from frame ``lock_frame`` on."""
    window = RecordingWindow()
    vis = meshcat.Visualizer(window=window)
    data = arm.model.createData()
    ids = [arm.model.getJointId(j) for j in arm.joint_names]
    offset = np.eye(4)
    offset[0, 3] = 0.5  # a link's box is centred half a link along its x axis
    for j in range(3):
        box = vis[f"arm/link{j}/box"]
        box.set_object(mg.Box([1.0, 0.08, 0.04]), mg.MeshLambertMaterial(color=0x4477AA))
        box.set_transform(offset)
        ball = mg.MeshLambertMaterial(color=0xDDDDDD)
        vis[f"arm/link{j}/joint"].set_object(mg.Sphere(0.07), ball)
    red = mg.MeshLambertMaterial(color=0xD62728)
    vis[f"arm/link{locked}/lock"].set_object(mg.Sphere(0.1), red)
    line = mg.Line(mg.PointsGeometry(P.T.astype(np.float32)), mg.LineBasicMaterial(color=0x222222))
    vis["path"].set_object(line)
    anim = Animation(default_framerate=fps)
    for f, q in enumerate(frames):
        pin.forwardKinematics(arm.model, data, arm.to_pinocchio(q))
        with anim.at_frame(vis, f) as frame:
            for j, jid in enumerate(ids):
                frame[f"arm/link{j}"].set_transform(data.oMi[jid].homogeneous)
            size = 1.0 if f >= lock_frame else 1e-3
            frame[f"arm/link{locked}/lock"].set_property("scale", "vector3", [size] * 3)
    vis.set_animation(anim, play=True, repetitions=1000)
    top = (np.array([[-1.0, -1.0, 0.0], [3.0, 2.5, 0.0]]), np.array([0.0, 0.0, 1.0]))
    return static_html(window.commands, title="a lock and the recovery", frame_box=top)


class Page:
    """An HTML page shown inline, as an iframe of its own document."""

    def __init__(self, text):
        self.text = text

    def _repr_html_(self):
        doc = html.escape(self.text)
        return f'<iframe srcdoc="{doc}" style="width:100%;height:420px;border:0"></iframe>'


page = animation_page(frames, k_lock, i_lock)
(workdir / "lock_and_recovery.html").write_text(page, encoding="utf-8")
print("wrote", workdir / "lock_and_recovery.html", f"({len(page) / 1e6:.1f} MB)")
display(Page(page))

# %% [markdown]
# ## 8.5 Where may a joint lock? Safe lock angles
#
# Turn the question around: for the whole path (all 60 points), at which lock angles θ of each
# joint does the path stay inside W_k(θ)? `safe_lock_angles` tries θ at 5° steps: *safe* when
# every point is reached (a configuration within the limits puts the tool within 1e-6 m of
# it), *unsafe* when a point is proven out of reach. A brake or an artificial limit that keeps
# joint k inside its safe set keeps the task possible (docs/theory.md §10.5; on the command
# line `ftpin workspace planar3r --safe-lock-angles POINTS`).

# %%
lock = safe_lock_angles(arm, path)
print(lock.summary())
fig, axes = plt.subplots(1, 3, figsize=(12, 3), sharey=True)
for j in range(3):
    a = np.degrees(lock.angles[j][:, 0])
    axes[j].plot(a, 100 * lock.share(j), "k-")
    safe = lock.status[j] == 0
    axes[j].fill_between(
        a, 0, 100, where=safe, color="#2ca02c", alpha=0.3, step="mid", label="safe"
    )
    axes[j].set_xlabel(f"lock angle of {arm.joint_names[j]} [deg]")
    axes[j].legend(loc="lower center")
axes[0].set_ylabel("path points reached [%]")
plt.tight_layout()
plt.show()

# %% [markdown]
# ## Summary
#
# * A motion is checked entry by entry: every failure set at every instant; on the planar 3R
#   the answers are exactly the closed-form annuli.
# * The redundancy is worth spending: along the same path the planned motion keeps the
#   worst-case ρ higher and survives a lock at many more instants than the pseudo-inverse
#   motion — though a gradient finds a local maximum, not always the best posture.
# * Safe lock angles turn the same machinery into design numbers for brakes and limits.

# %%
# the numbers this tutorial teaches
assert compared == 2 * 3 * S  # every entry compared, and all agree
assert planned.worst >= pinv.worst
assert (planned.share_survivable or 0) > (pinv.share_survivable or 0) + 0.15
assert planned.max_error <= 1e-6 and cont.tracked and cont.max_error <= 1e-6
assert np.all(cont.q[:, k_lock] == Qp[i_lock, k_lock])  # the locked joint never moves
# a local maximum: the null-space gradient of mu_p vanishes at the end, while the best posture
# there (link 3's direction scanned, then the 2R inverse kinematics) attains 1/sqrt(3)
J6 = arm.jacobian(Qp[-1])
M = measure_gradient(J6, [0, 1], "relative", 1)
PN = np.eye(3) - np.linalg.pinv(J6[:2]) @ J6[:2]
assert np.linalg.norm(PN @ M.gradient) < 0.01 * M.value and M.value < 0.8 / math.sqrt(3)
phis = np.linspace(-np.pi, np.pi, 3600, endpoint=False)
wrist = complex(*P[-1, :2]) - np.exp(1j * phis)
e2 = np.arccos(np.clip((np.abs(wrist) ** 2 - 2) / 2, -1, 1))
e1 = np.angle(wrist) - np.arctan2(np.sin(e2), 1 + np.cos(e2))
manifold = np.column_stack([e1, e2, np.angle(np.exp(1j * (phis - e1 - e2)))])
values = measure_values(arm.jacobian(manifold, task="vx,vy"), "relative", 1)
best = float(np.max(np.min(values, axis=1)))
assert abs(best - 1 / math.sqrt(3)) < 1e-3 and np.max(planned.index) < best
assert "<script src=" not in page and len(page) > 100_000
print("notebook 8: all checks passed")

# %% [markdown]
# ## Exercises
#
# Solutions in the collapsed cells below, each checked against a closed form.
#
# 1. **Where may joint 2 lock?** Joint 2 locks at θ. Show that the whole path stays reachable
#    exactly when 2 |cos(θ/2)| > r_max − 1, r_max the largest distance of a path point from
#    the base (use a = |1 + e^{iθ}| = 2 |cos(θ/2)| and r_min > 1 for this path). Compute the
#    safe interval |θ| < θ_max and compare it with `safe_lock_angles`.
# 2. **When may joint 1 lock?** With the closed form for joint 1 (the disk of radius 2 about
#    e^{iθ₁(t_i)}), find the instants at which a lock of joint 1 is survivable for the
#    pseudo-inverse motion, and compare them with its check.

# %% [markdown]
# ### Solutions

# %% tags=["hide-cell"] jupyter={"source_hidden": true, "outputs_hidden": true}
# 1. |a - 1| <= 1 < r_min always holds, so only a + 1 > r_max binds:
#    |theta| < 2 arccos((r_max - 1) / 2)
r = np.hypot(P[:, 0], P[:, 1])
theta_max = 2 * math.acos((r.max() - 1) / 2)
a2 = lock.angles[1][:, 0]
clear = np.abs(np.abs(a2) - theta_max) > math.radians(0.5)  # grid angles off the boundary
print(f"joint 2 is safe for |theta| < {math.degrees(theta_max):.2f} deg")
assert r.min() > 1
assert np.array_equal((lock.status[1] == 0)[clear], (np.abs(a2) < theta_max)[clear])

# %% tags=["hide-cell"] jupyter={"source_hidden": true, "outputs_hidden": true}
# 2. joint 1 locked at theta_1(t_i): survivable when every later point is within 2 of
#    e^{i theta_1(t_i)} (strictly: on the circle itself the 2R is stretched, singular)
assert pinv.trajectory is not None and pinv.check is not None
Qb = pinv.trajectory.q
z = P[:, 0] + 1j * P[:, 1]
closed = [i for i in range(S - 1) if np.max(np.abs(z[i + 1 :] - np.exp(1j * Qb[i, 0]))) < 2]
status = zip(pinv.check.instants, pinv.check.status[0], strict=True)
checked = [int(i) for i, st in status if st == SURVIVABLE and i < S - 1]
print(f"joint 1 may lock at {len(closed)} of {S - 1} instants: samples {closed}")
assert closed == checked and len(closed) > 0
assert all(annulus_margin(Qb, i, 0) > 0 for i in closed)
tmp.cleanup()
