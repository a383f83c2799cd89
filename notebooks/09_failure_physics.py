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
# # 9. The physics of a failure
#
# The indices of tutorials 1–8 put a unit torque on every joint, ignore gravity and look at an
# arm at rest. A user certifying a real arm asks three more questions after a failure: **do
# the strong and the weak motors count alike? Can the healthy joints hold the arm, or does it
# fall? And what does a brake do to a moving tool?** (docs/theory.md §3 *Limit-weighted
# indices* and §9; Yoshikawa 1985 for the torque-normalised index.)
#
# **After this tutorial you can**
#
# 1. weight the dynamic indices by the effort limits, w(J H⁻¹ T), and the kinematic ones by
#    the velocity limits, w(J V), and say why this is the same core computation in other
#    joint coordinates;
# 2. compute the holding torques g(q) of an arm under gravity and the holding margin of each
#    failure, and map it over two joints;
# 3. predict the first moments of a free fall and check ftpin's integration against a
#    pendulum;
# 4. decide whether the healthy joints can arrest a free-swinging joint;
# 5. compute the tool velocity jump when a brake engages, and find the worst instant of a
#    motion.

# %% [markdown]
# ## 9.1 Weighting by the actuators' limits
#
# With T = diag(τ_max) a torque τ = T τ' with |τ'_j| ≤ 1 is one every motor can give, so the
# accelerations the tool can reach are those of J H⁻¹ T τ': the **effort-weighted dynamic
# manipulability** is d_T = w(J H⁻¹ T), and a locked failure's is w(J_A H_AA⁻¹ T_A). The
# same with V = diag(q̇_max) for velocities: w_V = w(J V). Both are the core's indices of a
# change of joint coordinates (q̇ = V q̇' gives J' = J V, H' = V H V, τ' = V τ), and for any
# invertible M
#
# $$w(J M^{-1}) = \frac{w(J)\, w(M N)}{|\det M|}, \qquad
#   d_T = \frac{w(J)\, w(T^{-1} H N)\, \det T}{\det H}$$
#
# with N an orthonormal basis of null(J) (M = T⁻¹H; T = I is (4.9)). We take the planar 3R
# of tutorial 1 with a strong shoulder and a weak wrist and check both against the direct
# product, computed with numpy's SVD.

# %%
import math

import matplotlib.pyplot as plt
import numpy as np
from planar import planar_urdf
from scipy.integrate import solve_ivp

import ftpin
from ftpin.motion import Trajectory
from ftpin.physics import arrest, free_fall, holding_torques, velocity_jump

G = 9.81  # [m/s^2]
GRAVITY = (0.0, -G, 0.0)  # the arm moves in the vertical (x, y) plane, y up


def with_limits(urdf: str, efforts, velocities=(2.0, 2.0, 2.0)) -> str:  # type: ignore[no-untyped-def]
    """The URDF with the k-th joint's effort [N m] and velocity [rad/s] limits replaced."""
    for e, v in zip(efforts, velocities, strict=False):
        urdf = urdf.replace('effort="100" velocity="2"', f'effort="{e}" velocity="{v}"', 1)
    return urdf


def num(x: float | None) -> float:
    """An index the report holds (``None`` only where it does not apply)."""
    assert x is not None
    return float(x)


def w(M: np.ndarray) -> float:
    """w(M) = the product of the singular values of an m x k matrix, k >= m."""
    return float(np.prod(np.linalg.svd(M, compute_uv=False)))


EFFORT = (300.0, 120.0, 30.0)  # [N m]
arm3 = ftpin.Arm.from_urdf(with_limits(planar_urdf(), EFFORT, (1.0, 2.0, 4.0)), tip="tool")
q = np.radians([20.0, 50.0, -70.0])
rep = ftpin.analyze(arm3, q, task="vx,vy", failures=1, weighted="effort")
plain = ftpin.analyze(arm3, q, task="vx,vy", failures=1)
J, H = rep.jacobian, rep.inertia
assert H is not None
T = np.diag(EFFORT)
print(
    f"d = {plain.dynamic_manipulability:.6g} [kg^-2 m^-2],  d_T = {rep.dynamic_manipulability:.6g}"
)
print(f"direct w(J H^-1 T) = {w(J @ np.linalg.solve(H, T)):.6g} [m^2 s^-4]")
for k, name in enumerate(arm3.joint_names):
    A = [j for j in range(3) if j != k]
    direct = w(J[:, A] @ np.linalg.solve(H[np.ix_(A, A)], T[np.ix_(A, A)]))
    fr = rep.failure([name])
    before = plain.failure([name]).relative_dynamic
    print(f"{name} locked: weighted d {fr.dynamic_locked:.6g}, direct {direct:.6g}, "
          f"relative {fr.relative_dynamic:.3f} (unweighted {before:.3f})")  # fmt: skip

# %% [markdown]
# The unweighted index (every motor 1 N m) says a locked wrist costs almost every
# acceleration of the tool; weighted, the 30 N m wrist motor counts for what it gives, and
# losing it costs far less, while losing the 300 N m shoulder costs more. The weighting
# changes no rank: a failure that is exactly intolerant stays so, and the one decision per
# failure (its relative index at most 10⁻⁶) is taken on the weighted system. The effort
# weighting leaves the kinematic indices alone, the velocity weighting the dynamic ones.

# %% [markdown]
# ## 9.2 Holding torques under gravity
#
# At rest the equation of motion H q̈ + b = τ with q̇ = 0, q̈ = 0 leaves τ = g(q) = ∂V/∂q,
# V the potential energy. For the planar 2R of uniform rods (mass m, length l each) in a
# vertical plane, with angles from the horizontal,
#
# $$g_1 = m g l\,(\tfrac32 \cos\theta_1 + \tfrac12 \cos(\theta_1+\theta_2)), \qquad
#   g_2 = \tfrac12 m g l \cos(\theta_1+\theta_2).$$
#
# A brake holds its own joint's share; the **holding margin** of a failure is
# μ = min over the healthy joints of 1 − |τ_j| / τ_max,j, negative when they cannot hold.

# %%
m, L = 10.0, 1.0
arm2 = ftpin.Arm.from_urdf(planar_urdf((L, L), mass=m), tip="tool")  # 100 N m per joint


def g_closed(t1: float, t2: float) -> np.ndarray:
    return m * G * L * np.array([1.5 * math.cos(t1) + 0.5 * math.cos(t1 + t2),
                                 0.5 * math.cos(t1 + t2)])  # fmt: skip


q2 = np.radians([40.0, -30.0])
h = holding_torques(arm2, q2, gravity=GRAVITY)
print("holding torques [N m]:", h.torque.round(4), " closed form:", g_closed(*q2).round(4))
print(f"margin mu = {float(h.holding_margin):.4f}; with joint 1 braked: "
      f"{float(holding_torques(arm2, q2, ['joint1'], GRAVITY).holding_margin):.4f}")  # fmt: skip

cmap = ftpin.configuration_map(arm2, "holding_margin", ["joint1", "joint2"], grid=(91, 91),
                               gravity=GRAVITY, progress=False)  # fmt: skip
X, Y = np.meshgrid(np.degrees(cmap.x), np.degrees(cmap.y))
fig, ax = plt.subplots(figsize=(6.5, 5))
cs = ax.contourf(X, Y, cmap.values, levels=np.linspace(-2.0, 1.0, 13), cmap="RdYlGn")
ax.contour(X, Y, cmap.values, levels=[0.0], colors="k", linewidths=1.5)
fig.colorbar(cs, ax=ax, label="holding margin μ [1]")
ax.set_xlabel("θ₁ [deg]")
ax.set_ylabel("θ₂ [deg]")
ax.set_title("planar 2R, 10 kg rods, 100 N m motors: μ ≥ 0 where it holds (black: μ = 0)")
plt.show()

# %% [markdown]
# The arm can hold itself only near the vertical: stretched out horizontally joint 1 needs
# 2 m g l = 196 N m. A failure does not change g(q) at rest; it changes *who* must give it.

# %% [markdown]
# ## 9.3 Free fall
#
# Joint 2 swings free (τ₂ = 0) while joint 1 keeps the torque that held the arm,
# τ₁ = g₁(q). From rest q̈(0) = H⁻¹(τ − g) = −H⁻¹ e₂ g₂, with the 2R's inertia
#
# $$H = m l^2 \begin{pmatrix} \tfrac53 + \cos\theta_2 & \tfrac13 + \tfrac12\cos\theta_2 \\
#   \tfrac13 + \tfrac12\cos\theta_2 & \tfrac13 \end{pmatrix}.$$
#
# With joint 1 braked instead, joint 2 is a rod swinging about its end, a pendulum:
# θ̈₂ = −(3 g / 2 l) cos(θ₁ + θ₂). `free_fall` integrates with RK4 and times the fall of
# the tool point to a distance (error from a second run at half the step); we compare its
# motion with scipy's DOP853 on the pendulum equation.

# %%
c2 = math.cos(q2[1])
H2 = m * L**2 * np.array([[5 / 3 + c2, 1 / 3 + c2 / 2], [1 / 3 + c2 / 2, 1 / 3]])
qdd_closed = -np.linalg.solve(H2, np.array([0.0, g_closed(*q2)[1]]))
fall = free_fall(arm2, q2, ["joint2"], GRAVITY, distance=0.2)
print("initial accelerations [rad/s^2]:", fall.qdd.round(6), " closed form:", qdd_closed.round(6))
print(f"the tool falls 0.2 m in {fall.time:.6f} s (error {fall.time_error:.1e} s)")

braked = free_fall(arm2, q2, ["joint2"], GRAVITY, locked=["joint1"], distance=math.inf,
                   horizon=1.0, step=1e-3)  # fmt: skip
ode = solve_ivp(lambda t, y: [y[1], -1.5 * G / L * math.cos(q2[0] + y[0])], (0.0, 1.0),
                [q2[1], 0.0], method="DOP853", rtol=1e-12, atol=1e-12,
                dense_output=True)  # fmt: skip
pendulum = ode.sol(braked.times)[0]
fig, ax = plt.subplots(figsize=(7, 3.8))
ax.plot(braked.times, np.degrees(braked.q[:, 1]), label="ftpin free_fall (RK4, h = 1 ms)")
ax.plot(braked.times[::50], np.degrees(pendulum[::50]), "o", label="pendulum, DOP853")
ax.set_xlabel("time after the failure t [s]")
ax.set_ylabel("θ₂ [deg]")
ax.set_title("joint 1 braked, joint 2 free: a rod swinging about its end")
ax.legend()
plt.show()
print(f"largest difference: {np.max(np.abs(braked.q[:, 1] - pendulum)):.2e} rad")

# %% [markdown]
# ## 9.4 Arrest
#
# Can joint 1, within |τ₁| ≤ τ_max, stop joint 2 from falling? At rest
# q̈₂ = (H⁻¹)₂₁ τ₁ − (H⁻¹ g)₂, so over the torque box it fills the interval
# c ± r with c = −(H⁻¹ g)₂ and r = |(H⁻¹)₂₁| τ_max. The free joint is **arrestable** when the
# interval contains 0: joint 1 can then decelerate it whichever way it moves.

# %%
Hi = np.linalg.inv(H2)
c, r = -(Hi @ g_closed(*q2))[1], abs(Hi[1, 0]) * 100.0
a = arrest(arm2, q2, ["joint2"], gravity=GRAVITY)
print(f"closed form [{c - r:.4f}, {c + r:.4f}] rad/s^2, ftpin [{a.lower[0]:.4f}, "
      f"{a.upper[0]:.4f}]: {'arrestable' if a.arrestable[0] else 'not arrestable'}")  # fmt: skip

# %% [markdown]
# ## 9.5 The instant of locking
#
# A brake stops its joints at once: the tool loses their share of its velocity,
# Δẋ = J_L q̇_L. For the planar arm, joint j's column of J is its rate times ẑ × (p − p_j),
# the tool's position relative to the joint turned by 90°, so |Δv| = |p − p_j| |q̇_j| for one
# locked joint. Along a motion the rates come from the samples (second-order central
# differences, `Trajectory.rates`), and the worst instant is where the jump is largest.

# %%
ts = np.linspace(0.0, 2.0, 81)
Qm = np.column_stack([0.6 * np.sin(1.5 * (ts - 1.2)), 0.4 + 0.5 * ts, -0.8 + 0.3 * np.cos(2 * ts)])
traj = Trajectory.of(arm3, Qm, ts)
jumps = velocity_jump(arm3, traj.q, traj.rates, [["joint1"], ["joint2"], ["joint3"]])
size = jumps.size("linear")  # (instants, sets) [m/s]
fig, ax = plt.subplots(figsize=(7, 3.8))
for k, name in enumerate(arm3.joint_names):
    ax.plot(ts, size[:, k], label=f"{name} locks")
worst = np.unravel_index(int(np.argmax(size)), size.shape)
ax.plot(ts[worst[0]], size[worst], "k*", ms=12, label="the worst instant")
ax.set_xlabel("instant of the lock t [s]")
ax.set_ylabel("tool velocity jump |Δv| [m/s]")
ax.legend()
plt.show()
print(f"worst: {arm3.joint_names[worst[1]]} locking at t = {ts[worst[0]]:.3f} s, "
      f"|dv| = {size[worst]:.4f} m/s")  # fmt: skip

# %% [markdown]
# ## 9.6 Checks
#
# Every number above against a computation ftpin does not make: the direct products by SVD,
# the closed-form g(q), H and arrest interval, the pendulum integrated by DOP853, and the
# velocity jump from the geometry.

# %%
rel = {
    n: (num(rep.failure([n]).relative_dynamic), num(plain.failure([n]).relative_dynamic))
    for n in arm3.joint_names
}
assert rel["joint3"][0] > 5 * rel["joint3"][1] and rel["joint1"][0] < rel["joint1"][1]
assert abs(num(rep.dynamic_manipulability) / w(J @ np.linalg.solve(H, T)) - 1) < 1e-10
for k, name in enumerate(arm3.joint_names):
    A = [j for j in range(3) if j != k]
    direct = w(J[:, A] @ np.linalg.solve(H[np.ix_(A, A)], T[np.ix_(A, A)]))
    assert abs(num(rep.failure([name]).dynamic_locked) / direct - 1) < 1e-9
    assert (
        rep.failure([name]).relative_manipulability == plain.failure([name]).relative_manipulability
    )
vel = ftpin.analyze(arm3, q, task="vx,vy", failures=1, weighted="velocity")
assert abs(vel.manipulability / w(J @ np.diag([1.0, 2.0, 4.0])) - 1) < 1e-12
assert np.allclose(h.torque, g_closed(*q2), rtol=1e-12, atol=1e-12)
i, j = 30, 70
assert abs(cmap.values[j, i] - np.min(1 - np.abs(g_closed(cmap.x[i], cmap.y[j])) / 100)) < 1e-12
assert np.allclose(fall.qdd, qdd_closed, rtol=1e-10)
assert fall.time is not None and fall.time_error < 1e-9
assert np.max(np.abs(braked.q[:, 1] - pendulum)) < 1e-9 and np.all(braked.q[:, 0] == q2[0])
assert abs(a.lower[0] - (c - r)) < 1e-9 and abs(a.upper[0] - (c + r)) < 1e-9
P = np.array([arm3.tip_placement(qk).translation[:2] for qk in traj.q])
for k in range(3):
    pj = np.array([
        [sum(math.cos(s) for s in np.cumsum(qk)[:k]), sum(math.sin(s) for s in np.cumsum(qk)[:k])]
        for qk in traj.q
    ])  # fmt: skip
    assert np.allclose(size[:, k], np.linalg.norm(P - pj, axis=1) * np.abs(traj.rates[:, k]),
                       rtol=1e-10)  # fmt: skip
print("notebook 9: all checks passed")

# %% [markdown]
# ## Exercises
#
# Solutions in the collapsed cells below, each checked against a closed form.
#
# 1. **How far may the stretched 2R lean?** With θ₂ = 0 the arm is one rod of 2 l. Find the
#    angle θ₁ above the horizontal beyond which joint 1 (100 N m) can hold it, from g₁, and
#    check it with `holding_torques` by bisection.
# 2. **Does the unit of the limits matter?** Scale every effort limit of the 3R by 3. Show
#    that d_T and every weighted dynamic index grow by 3^m (m = 2 task rows) and that the
#    relative dynamic indices and the decisions do not change; check with `analyze`.

# %% [markdown]
# ### Solutions

# %% tags=["hide-cell"] jupyter={"source_hidden": true, "outputs_hidden": true}
# 1. g_1 = m g l (3/2 + 1/2) cos(theta_1) = 2 m g l cos(theta_1) <= 100
theta_hold = math.acos(100.0 / (2 * m * G * L))
lo, hi = 0.0, math.pi / 2
for _ in range(60):
    mid = 0.5 * (lo + hi)
    ok = holding_torques(arm2, [mid, 0.0], gravity=GRAVITY).holds
    lo, hi = (lo, mid) if ok else (mid, hi)
print(f"joint 1 holds the stretched arm above {math.degrees(theta_hold):.3f} deg")
assert abs(hi - theta_hold) < 1e-12

# %% tags=["hide-cell"] jupyter={"source_hidden": true, "outputs_hidden": true}
# 2. w(J H^-1 (3 T)) = 3^m w(J H^-1 T): each of the m singular values grows by 3
arm3x = ftpin.Arm.from_urdf(with_limits(planar_urdf(), [3 * e for e in EFFORT]), tip="tool")
rep3 = ftpin.analyze(arm3x, q, task="vx,vy", failures=1, weighted="effort")
assert abs(num(rep3.dynamic_manipulability) / num(rep.dynamic_manipulability) - 9) < 1e-9
for a3, a1 in zip(rep3.failures, rep.failures, strict=True):
    d3 = num(a3.dynamic_locked if not a3.free else a3.dynamic_free)
    d1 = num(a1.dynamic_locked if not a1.free else a1.dynamic_free)
    assert abs(d3 / d1 - 9) < 1e-9
    assert abs(num(a3.relative_dynamic) - num(a1.relative_dynamic)) < 1e-12
    assert a3.fault_intolerant == a1.fault_intolerant
print("relative indices unchanged, d_T x 9")
