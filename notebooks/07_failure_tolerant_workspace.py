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
# # 7 · The failure-tolerant workspace
#
# Notebooks 1–6 measured how well an arm moves *at* a configuration. The question an
# operator faces is global: **if a joint locks somewhere during the work, can the arm still
# reach every point of the task?** The answer is the failure-tolerant workspace (FTW,
# docs/theory.md §7; Paredis & Khosla 1996, Bader & Maciejewski 2020).
#
# **After this tutorial you can**
#
# 1. define the pre-failure workspace W, the post-failure workspaces W_k(θ) and the FTW, and
#    draw them for the planar 3R, whose post-failure workspaces are **annuli**;
# 2. explain why the equal-link 3R has no FTW at all with full-circle joint ranges, and why
#    *artificial* joint limits kept before any failure buy one;
# 3. search the optimal artificial limits (`optimal_limits`) and check the result against
#    the literature's optimum (±18.2074°, ±111.3415°, ±111.3415°, FTW 3.561 m²) and against
#    a brute-force evaluation written here without ftpin;
# 4. read the error of the general (sampled) method against its boundary band, and see that
#    the Panda has no FTW at all;
# 5. say what two failures do to a planar 3R, rank the structures of a design family by
#    their workspace (the global criterion notebook 6 could not see), and turn an FTW into a
#    probability of completing a task.
#
# Reading time about 20 minutes; running it about a minute of CPU. Its pictures go to a
# temporary folder that is deleted at the end: the notebook writes nothing beside itself.

# %%
import math
import tempfile
import time
from pathlib import Path

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
from IPython.display import Image, display
from matplotlib.patches import Circle, Wedge
from planar import brute_force_ftw, draw_ranking

import ftpin
from ftpin import indices as ix
from ftpin.design import structure_family
from ftpin.workspace import (
    completion_probability,
    failure_tolerant_workspace,
    family_arms,
    optimal_limits,
    rank_by_workspace,
)

tmp = tempfile.TemporaryDirectory(prefix="ftpin_nb07_")  # deleted when the notebook ends
workdir = Path(tmp.name)
arm = ftpin.Arm.from_example("planar3r")  # unit links along x, joints about z, full circle
deg = math.radians


def png(result, name):
    """``result.plot``'s PNG in the temporary folder, its path returned. ftpin draws its PNGs
    with matplotlib's file backend: the notebook's own backend is restored afterwards."""
    backend = matplotlib.get_backend()
    result.plot(workdir / name)
    plt.switch_backend(backend)
    return workdir / name


# %% [markdown]
# ## 7.1 The sets
#
# * Each joint i has physical limits Φ_i (here the full circle) and **artificial limits**
#   A_i ⊆ Φ_i that the controller keeps *before* a failure.
# * W = x(A₁ × A₂ × A₃): the tool points the healthy arm reaches.
# * Joint k locks at some θ ∈ A_k (a failure may happen anywhere the arm works); the other
#   joints may then use their full physical ranges: W_k(θ) = x({θ} × Φ_rest).
# * **FTW = W ∩ ⋂_k ⋂_{θ ∈ A_k} W_k(θ)**: the points that stay reachable whichever joint
#   locks, wherever it locks.
#
# For the planar 3R (θ₁ the direction of link 1, θ₂, θ₃ relative) the two healthy joints
# form a 2R, and a 2R's workspace is an annulus (docs/theory.md §7.2):
#
# * W₁(θ) = { p : |l₂ − l₃| ≤ |p − l₁e^{iθ}| ≤ l₂ + l₃ }: a disk of radius 2 about the
#   elbow e^{iθ} for unit links;
# * W₂(θ) = { p : ||c| − l₃| ≤ |p| ≤ |c| + l₃ }, c = l₁ + l₂e^{iθ}, |c| = 2|cos(θ/2)|;
# * W₃(θ) = { p : |l₁ − L| ≤ |p| ≤ l₁ + L }, L = |l₂ + l₃e^{iθ}| = 2|cos(θ/2)|.
#
# So ⋂_θ W₂(θ) is itself an annulus about the base, with inner radius max_θ ||c| − 1| and
# outer radius min_θ |c| + 1. Draw W₂(θ) for a few lock angles, first with A₂ the full
# circle, then with A₂ = ±111.34°.


# %%
def ring(ax, inner, outer, colour, label, centre=(0.0, 0.0)):
    """Draw the annulus inner <= |p - centre| <= outer [m]."""
    ax.add_patch(
        Wedge(centre, outer, 0, 360, width=outer - inner, alpha=0.25, color=colour, label=label)
    )


def lock2_radii(theta):
    """Radii of W_2(theta), joint 2 locked at theta [rad], unit links [m]."""
    c = 2 * abs(math.cos(theta / 2))
    return abs(c - 1), c + 1


fig, axes = plt.subplots(1, 2, figsize=(11, 5.2))
panels = (("A₂ = full circle", 180.0), ("A₂ = ±111.34°", 111.3415))
for ax, (title, a2) in zip(axes, panels, strict=True):
    for th, colour in ((0.0, "tab:blue"), (a2 / 2, "tab:green"), (a2, "tab:red")):
        lo, hi = lock2_radii(deg(th))
        ring(ax, lo, hi, colour, f"W₂({th:.0f}°): {lo:.2f} ≤ |p| ≤ {hi:.2f} m")
    inner = max(lock2_radii(deg(th))[0] for th in np.linspace(-a2, a2, 721))
    outer = min(lock2_radii(deg(th))[1] for th in np.linspace(-a2, a2, 721))
    for r in {inner, outer}:
        ax.add_patch(Circle((0, 0), r, fill=False, lw=2, ls="--", color="k"))
    ax.plot([], [], "k--", label=f"⋂ over A₂: {inner:.3f} ≤ |p| ≤ {outer:.3f} m")
    ax.set_xlim(-3.2, 3.2)
    ax.set_ylim(-3.2, 3.2)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"joint 2 locked, {title}")
    ax.legend(loc="lower left", fontsize=8)
plt.tight_layout()
plt.show()

full = failure_tolerant_workspace(arm, resolution=0.05)  # A = Φ: the full circle everywhere
print(full.summary())

# %% [markdown]
# With A₂ the full circle, joint 2 may lock at 180°, folding link 2 back onto link 1: then
# only the disk |p| ≤ 1 is left, while a lock at 0° leaves the annulus 1 ≤ |p| ≤ 3. Only the
# circle |p| = 1 is in both, so the set tolerant to joint 2 has zero area and the
# **FTW is empty** (ftpin's exact method agrees: 0 m²). Limiting joint 2 to ±111.34° keeps
# |c| ≥ 2 cos 55.67° = 1.128, and the annulus 1 ≤ |p| ≤ 2.128 survives every lock. Limiting
# the joints *before* a failure is what buys fault tolerance; the price is a smaller W.
#
# ## 7.2 The optimal artificial limits, searched live
#
# Which limits give the largest FTW? Wide limits give a large W but small tolerant sets,
# narrow ones the reverse. `optimal_limits` searches them (docs/theory.md §7.6): random
# starts (each joint's width and position inside Φ), Nelder-Mead polish of the best, then the
# winner evaluated again more finely (a grid flatters the winner of a search), with an
# error bound. On the planar 3R every evaluation is a polar quadrature of the exact sets,
# smooth in the limits. A small search, 6 starts and one polish at 8 cm, takes well under a
# minute of CPU (about 6 s on the 2-core machine the site is built on;
# printed below); `ftpin workspace optimize planar3r` runs the full one.

# %%
t0 = time.process_time()
opt = optimal_limits(arm, starts=6, polish=1, resolution=0.08, seed=0)
cpu = time.process_time() - t0
print(opt.summary("m^2"))
found_deg = [
    (math.degrees(a), math.degrees(b))
    for a, b in zip(opt.limits.lower, opt.limits.upper, strict=True)
]
print("found [deg]:", [f"{a:.2f}:{b:.2f}" for a, b in found_deg])
print(f"{opt.evaluations} evaluations in {cpu:.1f} s of CPU ({opt.seconds:.1f} s wall)")

literature = [(-deg(18.2074), deg(18.2074)), (-deg(111.3415), deg(111.3415))]
literature.append(literature[1])
lit_limits = dict(zip(arm.joint_names, literature, strict=True))
lit = failure_tolerant_workspace(arm, lit_limits, resolution=0.04)

# %% [markdown]
# The search lands within a degree of the literature's optimum (Bader &
# Maciejewski 2020: ±18.2074°, ±111.3415°, ±111.3415°, FTW 3.561 m²). To check the *areas*
# without trusting ftpin, `planar.brute_force_ftw` evaluates the FTW on 1 cm pixels with
# nothing but numpy: every lock angle of a scan of A_k tested against its annulus, and W
# tested by the inverse kinematics of the 2R left when θ₁ is scanned over A₁ (ftpin's exact
# method scans θ₂ instead). It takes a few seconds per limit set.

# %%
brute_lit, lit_pts = brute_force_ftw((1, 1, 1), literature, 0.01)
brute_found, _ = brute_force_ftw(
    (1, 1, 1), list(zip(opt.limits.lower, opt.limits.upper, strict=True)), 0.01
)
print(
    f"literature's limits: brute force {brute_lit:.4f} m^2, ftpin exact (4 cm) "
    f"{lit.ftw_measure:.4f} m^2 (band {lit.band:.3f})"
)
print(
    f"limits found here:   brute force {brute_found:.4f} m^2, ftpin {opt.measure:.4f} "
    f"± {opt.error:.4f} m^2"
)
print(
    f"random starts: median {np.median(opt.start_measures):.3f}, best "
    f"{max(opt.start_measures):.3f} m^2; full-circle limits {opt.full_circle_measure:.3f} m^2"
)

display(Image(filename=png(lit, "ftw_optimum.png")))

# %% [markdown]
# The picture shows W (light), the FTW (green) and the border of the set tolerant to the
# worst joint. The FTW is about a third of W and lies inside the annulus 1 ≤ |p| ≤ 2.128 of
# §7.1: joints 2 and 3 decide its radii, joint 1 (whose lock leaves disks of radius 2 about
# the elbow e^{iθ}) and W its angular extent. The landscape has many local optima — the
# random starts give a median of a few tenths of a m² — so the search starts from many
# points.
#
# ## 7.3 Two methods that check each other
#
# The planar 3R has closed forms; any other arm uses the general method: task-space cells
# hit by joint-space samples, lock angles cut into bins. A cell counts when its centre is in
# the set, up to the lock bins: an error of either sign within the band of boundary cells,
# which shrinks with the cell size (docs/theory.md §7.3).

# %%
coarse = failure_tolerant_workspace(arm, lit_limits, resolution=0.08, method="sampled")
fine = failure_tolerant_workspace(arm, lit_limits, resolution=0.04, method="sampled")
print(
    f"exact {lit.ftw_measure:.3f}, sampled 8 cm {coarse.ftw_measure:.3f} "
    f"(band {coarse.band:.3f}), 4 cm {fine.ftw_measure:.3f} (band {fine.band:.3f}) m^2"
)

# %% [markdown]
# ## 7.4 Two failures
#
# With f = 2 the FTW must survive every *pair* of locked joints. A planar 3R with two joints
# locked has one joint left: its tool moves on a circle, a set of zero area, so its FTW is
# empty for any limits (docs/theory.md §7.1). ftpin says so instead of reporting a grid's
# noise, and its single-failure sets are those of f = 1. A planar task needs at least four
# joints to tolerate two failures.

# %%
two = failure_tolerant_workspace(arm, lit_limits, failures=2, resolution=0.04)
print(two.summary())

# %% [markdown]
# ## 7.5 The Panda
#
# The same call works for any URDF; for a 3-D task the measure is a volume. Joint 7 of the
# Panda turns about the flange axis, which passes through the tool point, so its failure
# costs nothing; a locked base joint only rotates the rest of the workspace.
#
# The Panda with its physical limits has **no** failure-tolerant workspace, and the general
# method finds no FTW cell even on coarse cells of 15 cm and 10 cm (a method that counted
# every cell *meeting* a set used to report about 0.2 m³ at 15 cm, all of it boundary band,
# not volume): the set tolerant to the elbow, joint 4, is empty. Locked folded, the elbow
# (joint 4, notebook 3's worst joint) keeps the tool within 0.43 m of the shoulder, locked
# stretched at least 0.49 m away, and no point is reachable in both (docs/theory.md §7.3).

# %%
panda = ftpin.Arm.from_example("panda")
pw = {r: failure_tolerant_workspace(panda, resolution=r) for r in (0.15, 0.10)}
print(pw[0.15].summary())
for r, ws in pw.items():
    interior = np.count_nonzero(ws.ftw & ~ws.grid.boundary(ws.ftw))
    print(
        f"{r:.2f} m cells: FTW {ws.ftw_measure:.4f} m^3, band {ws.band:.4f} m^3, "
        f"interior cells {interior}"
    )

# %% [markdown]
# ## 7.6 Ranking a design family by its workspace
#
# Notebook 6 built a *family* of arms from one optimal Jacobian: column permutations give
# different arms with the same local fault tolerance at the design posture, and it chose
# among them by size and by robustness. The workspace is the global criterion: arms that are
# locally identical can differ widely in their FTW (Ben-Gharbia, Maciejewski & Roberts
# 2014; docs/theory.md §7.7). A planar example keeps it fast: three joint lines about z
# through three points, the tool at the origin. `structure_family` gives the 3! = 6
# orderings, `family_arms` makes each an arm (DH table, URDF), and `rank_by_workspace` sorts
# them by their FTW, each with the same artificial limits ±60°.

# %%
feet = np.array([[-1.0, 0.15, 0.0], [-0.6, -0.2, 0.0], [-0.25, 0.1, 0.0]])
zaxis = np.array([0.0, 0.0, 1.0])
J_design = np.vstack([np.cross(feet, zaxis).T, np.tile(zaxis, (3, 1)).T])  # (6, 3) lines
members = family_arms(J_design, structure_family(J_design))
limits60 = {f"joint{k}": (-deg(60), deg(60)) for k in (1, 2, 3)}
ranking = rank_by_workspace([m.urdf for m in members], limits60, task="vx,vy", resolution=0.04)
rho_nominal = []
for m in members:
    member = ftpin.Arm.from_urdf(m.urdf)
    J = member.jacobian(np.array(m.table.q_nominal), task="vx,vy")
    rho_nominal.append(np.sort(ix.relative_manipulabilities(J, 1)))
sampled_rank = [
    failure_tolerant_workspace(
        ftpin.Arm.from_urdf(members[r.index].urdf),
        limits60,
        task="vx,vy",
        resolution=0.04,
        method="sampled",
        progress=False,
    )
    for r in ranking
]
for r, s in zip(ranking, sampled_rank, strict=True):
    print(
        f"{r.rank}. {r.name}, joint order {members[r.index].permutation}: FTW {r.measure:.3f} m^2 "
        f"({100 * r.share:.0f} % of W); sampled method {s.ftw_measure:.3f} (band {s.band:.3f})"
    )
print("single-failure rho at the design posture, every member:", rho_nominal[0].round(4))

fig, ax = plt.subplots(figsize=(7, 3.4))
draw_ranking(
    ax,
    [f"{r.name}\n{members[r.index].permutation}" for r in ranking],
    [r.measure for r in ranking],
    [s.ftw_measure for s in sampled_rank],
    [s.band for s in sampled_rank],
    "six arms with the same local fault tolerance, limits ±60°",
)
plt.tight_layout()
plt.show()

# %% [markdown]
# Every member has the same relative manipulabilities at the design posture, yet two of the
# six orderings keep no FTW at all with these limits and two almost none, while the best
# keeps about a tenth of its W: the order of the joints along the chain decides how much of
# the task survives a lock. The sampled method agrees with each exact area within its band.
# (The members' W differ too: the same limits mean different postures for different link
# lengths, which is why `rank_by_workspace(..., limits="optimal")` ranks each member with
# its own optimal limits, at the cost of one search per member.) A designer ranks the family
# by its workspace before building (`ftpin design family J --rank workspace` on the command line).
#
# ## 7.7 Probability of task completion
#
# Joints fail independently with probability p_i during the task and lock at an unknown
# angle. A point is completed if no joint fails, or if one fails and the point is tolerant
# to it (docs/theory.md §7.5): P(x) = Π(1 − p) + Σ_{tolerated k} p_k Π_{j≠k}(1 − p_j).

# %%
cm = completion_probability(lit, 0.05)
display(Image(filename=png(cm, "completion_planar3r.png")))
print(f"P over W: mean {cm.mean:.4f}, min {cm.minimum:.4f}")

# %% [markdown]
# ## Summary
#
# * The post-failure workspaces of a planar 3R are annuli; their intersection over the lock
#   angles is the set tolerant to a joint, and the FTW is W intersected with all of them.
# * Full-circle joints leave the equal-link 3R no FTW; artificial limits buy one. The optimum
#   (±18.2°, ±111.3°, ±111.3°) keeps 3.56 m², about a third of W; a search of a few seconds
#   of CPU finds it within a degree.
# * The sampled method's error lies within its boundary band: read an FTW with its band. The
#   Panda has no FTW: some lock of its elbow cuts off every point.
# * Two failures need at least four joints in the plane; a design family is ranked by its
#   workspace, which local indices cannot see.
#
# ### Checks

# %%
LIT_FTW = 3.561  # m^2, Bader & Maciejewski (2020) for the limits above
# 7.1: the annuli, and no FTW with full-circle limits
assert full.ftw_measure == 0.0 and full.w_measure > 27
assert math.isclose(lock2_radii(deg(111.3415))[1], 1 + 2 * math.cos(deg(111.3415 / 2)))
assert math.isclose(2 * math.cos(deg(111.3415 / 2)), 1.128, abs_tol=1e-3)
# 7.2: the search's limits within 1 deg of the literature's, its FTW within its error bound
# plus 0.2 % of the literature's, and the brute-force areas agree with both
for (a, b), (la, lb) in zip(
    found_deg, [(-18.2074, 18.2074)] + [(-111.3415, 111.3415)] * 2, strict=True
):
    assert abs(a - la) < 1.0 and abs(b - lb) < 1.0
assert abs(opt.measure - LIT_FTW) <= opt.error + 0.002 * LIT_FTW
assert abs(brute_lit - LIT_FTW) < 0.002 * LIT_FTW and abs(lit.ftw_measure - brute_lit) <= lit.band
assert brute_found <= brute_lit + 0.002 and abs(brute_found - opt.measure) < 0.005 * LIT_FTW
assert max(opt.start_measures) < opt.measure and opt.full_circle_measure == 0.0
assert 0.3 < lit.share < 0.35 and cpu < 60
# the brute-force FTW lies in the annulus of joints 2 and 3
r_pts = np.hypot(lit_pts[:, 0], lit_pts[:, 1])
assert r_pts.min() >= 1 - 0.01 and r_pts.max() <= 1 + 2 * math.cos(deg(111.3415 / 2)) + 0.01
# 7.3: the sampled method within the band of the exact one, closer on finer cells
for ws in (coarse, fine):
    assert lit.ftw_measure - lit.band <= ws.ftw_measure <= lit.ftw_measure + ws.band
assert abs(fine.ftw_measure - lit.ftw_measure) <= abs(coarse.ftw_measure - lit.ftw_measure)
assert abs(fine.ftw_measure - lit.ftw_measure) < 0.03 * lit.ftw_measure
# 7.4: two failures of a planar 3R leave no area; the single-failure sets are f = 1's
assert two.ftw_measure == 0.0
for k in arm.joint_names:
    assert two.tolerant_measure((k,)) == lit.tolerant_measure((k,))
# 7.5: the Panda has no FTW cell, not even on coarse cells: the elbow's tolerant set is empty
for ws in pw.values():
    assert ws.method == "sampled" and ws.w_measure > 3.0
    assert ws.ftw_measure == 0.0 and not np.any(ws.ftw)
    assert ws.tolerant_measure(("panda_joint4",)) == 0.0  # the elbow decides
    assert ws.tolerant_measure(("panda_joint7",)) == ws.w_measure  # its axis holds the tool
# 7.6: one local fault tolerance, six workspaces (two empty, two nearly), each exact area
#      within the sampled method's band
assert len(members) == 6 and all(np.allclose(r, rho_nominal[0], atol=1e-9) for r in rho_nominal)
assert [r.rank for r in ranking] == [1, 2, 3, 4, 5, 6]
measures = [r.measure for r in ranking]
assert measures == sorted(measures, reverse=True) and measures[-2:] == [0.0, 0.0]
assert measures[0] > 20 * measures[2] and 0.05 < ranking[0].share < 0.15
for r, s in zip(ranking, sampled_rank, strict=True):
    assert r.measure - s.band <= s.ftw_measure <= r.measure + s.band
# 7.7: P = 0.95^3 where no failure is tolerated, + 3 p (1-p)^2 on the FTW
assert abs(cm.minimum - 0.95**3) < 1e-12
assert abs(cm.probability[lit.ftw].min() - (0.95**3 + 3 * 0.05 * 0.95**2)) < 1e-12
print("notebook 7: all checks passed")

# %% [markdown]
# ## Exercises
#
# Solutions in the collapsed cell below, each checked against a closed form.
#
# 1. **The annulus of joint 3.** With A₃ = ±α, show that the set tolerant to joint 3 is the
#    annulus 1 ≤ |p| ≤ 1 + 2 cos(α/2) for α ≥ 60° (use L = 2|cos(θ/2)|). For α = 111.3415°,
#    compare its radii with the tolerant set ftpin computes (`lit.tolerant`, cell centres
#    `lit.grid.centres()`), within one cell.
# 2. **More reliable joints.** With every joint failing with probability p = 0.1, what is the
#    probability of completing the task at a point of the FTW, and at a point of W tolerant to
#    no failure? Compare with `completion_probability`.
# 3. **Widen joint 1.** Keep A₂, A₃ of the optimum and widen A₁ to ±40°. Predict from the
#    definition whether each tolerant set can grow, then compute the FTW.

# %% [markdown]
# ### Solutions

# %% tags=["hide-cell"] jupyter={"source_hidden": true, "outputs_hidden": true}
# 1. W_3(theta): |1 - L| <= |p| <= 1 + L with L in [2 cos(alpha/2), 2]: the intersection has
#    inner radius max |1 - L| = 1 (L = 2) when 2 cos(alpha/2) >= 0 ... <= 2, outer 1 + min L
alpha = deg(111.3415)
outer3 = 1 + 2 * math.cos(alpha / 2)
centres = lit.grid.centres()
r3 = np.hypot(centres[:, 0], centres[:, 1])[lit.tolerant[("joint3",)]]
h = lit.grid.resolution
print(f"tolerant to joint 3: {r3.min():.3f} .. {r3.max():.3f} m; closed form 1 .. {outer3:.3f} m")
assert r3.min() >= 1 - h and r3.max() <= outer3 + h and r3.max() > outer3 - 2 * h

# 2. P on the FTW = (1-p)^3 + 3 p (1-p)^2; untolerated points: (1-p)^3
cm1 = completion_probability(lit, 0.1)
print(f"p = 0.1: FTW {cm1.probability[lit.ftw].min():.4f} = 0.972, elsewhere min {cm1.minimum:.4f}")
assert math.isclose(cm1.probability[lit.ftw].min(), 0.9**3 + 3 * 0.1 * 0.9**2, abs_tol=1e-12)
assert math.isclose(cm1.minimum, 0.9**3, abs_tol=1e-12)

# 3. widening A_1 adds lock angles of joint 1 (its tolerant set can only shrink, an
#    intersection over more angles) and grows W; joints 2 and 3's annuli do not change
wide = dict(lit_limits, joint1=(-deg(40), deg(40)))
ws_wide = failure_tolerant_workspace(arm, wide, resolution=0.04)
print(f"A1 = +-40 deg: FTW {ws_wide.ftw_measure:.3f} m^2 against {lit.ftw_measure:.3f} m^2")
assert ws_wide.w_measure >= lit.w_measure
assert np.all(ws_wide.tolerant[("joint1",)] <= (lit.tolerant[("joint1",)] | ~lit.w))
assert ws_wide.ftw_measure < lit.ftw_measure
tmp.cleanup()
