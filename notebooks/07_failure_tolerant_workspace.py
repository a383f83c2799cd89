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
# # 7. The failure-tolerant workspace
#
# Local indices (notebooks 1-6) say how well an arm moves *at* a configuration. The
# global question is: **if a joint locks somewhere during the work, can the arm still
# reach every point of the task?** The answer is the failure-tolerant workspace (FTW,
# docs/theory.md section 7):
#
# * artificial limits A_i inside the physical limits Phi_i, kept before any failure;
# * W = x(A), the pre-failure workspace;
# * W_k(theta) = x(q_k = theta, other joints anywhere in Phi): joint k locked at theta;
# * FTW = W intersected with W_k(theta) for every joint k and every theta in A_k.
#
# The pictures are written into a temporary folder and shown here; the notebook writes
# nothing beside itself.

# %%
import math
import tempfile
from pathlib import Path

import numpy as np
from IPython.display import Image, display

import ftpin
from ftpin.workspace import (
    completion_probability,
    failure_tolerant_workspace,
)

workdir = Path(tempfile.mkdtemp(prefix="ftpin_nb07_"))  # the PNGs go here
arm = ftpin.Arm.from_example("planar3r")  # unit links, full-circle joints
full = failure_tolerant_workspace(arm, resolution=0.05)
print(full.summary())

# %% [markdown]
# With full-circle artificial limits the FTW of the equal-link 3R is **empty**: joint 2
# may lock at 180 degrees, folding link 2 onto link 1, and then only the disk |p| <= 1
# is left; locked at 0 it leaves the annulus 1 <= |p| <= 3. Only the circle |p| = 1 is
# in both. Limiting the joints *before* a failure is what buys fault tolerance.
#
# ## Optimal artificial limits
#
# `ftpin workspace optimize planar3r` (or `ftpin.workspace.optimal_limits`) searches
# the limits that maximise the FTW: random multi-start, then a Nelder-Mead polish
# (docs/theory.md §7.6). The search takes minutes.

# %% [markdown]
# **TODO (issue 26, part 2).** This section will run a small `optimal_limits` search live
# and compare its optimum with the one published for this arm (Bader & Maciejewski, 2020),
# once docs/theory.md §7.6 states the corrected optimum. Until then it quotes no optimal
# limits and no optimal FTW: the limits used below are the published ones, as an example
# of good limits, and nothing below depends on their being optimal.

# %%
deg = math.radians
limits = {
    "joint1": (-deg(18.2074), deg(18.2074)),
    "joint2": (-deg(111.3415), deg(111.3415)),
    "joint3": (-deg(111.3415), deg(111.3415)),
}
good = failure_tolerant_workspace(arm, limits, resolution=0.04)
print(good.summary())
good.plot(workdir / "ftw_planar3r.png")
display(Image(filename=workdir / "ftw_planar3r.png"))

rng = np.random.default_rng(0)
random_areas = []
for _ in range(20):
    lim = {}
    for j in arm.joint_names:
        a, b = np.sort(rng.uniform(-math.pi, math.pi, 2))
        lim[j] = (a, b)
    random_areas.append(
        failure_tolerant_workspace(arm, lim, resolution=0.08, w_area=False).ftw_measure
    )
print(f"random limits: best {max(random_areas):.3f} m^2, median {np.median(random_areas):.3f} m^2")

# %% [markdown]
# ## Two methods that check each other
#
# The planar 3R has closed forms (each W_k(theta) is an annulus); any other arm uses
# the general method: task-space cells hit by joint-space samples, lock angles cut into
# bins. Its lock-angle tables count every cell that *meets* a set, an over-estimate by
# part of the boundary band that shrinks with the cell size.

# %%
coarse = failure_tolerant_workspace(arm, limits, resolution=0.08, method="sampled")
fine = failure_tolerant_workspace(arm, limits, resolution=0.04, method="sampled")
exact = good
print(
    f"exact {exact.ftw_measure:.3f}, sampled 8 cm {coarse.ftw_measure:.3f} "
    f"(band {coarse.band:.3f}), 4 cm {fine.ftw_measure:.3f} (band {fine.band:.3f}) m^2"
)

# %% [markdown]
# ## The Panda
#
# The same call works for any URDF; for a 3-D task the measure is a volume. Joint 7 of
# the Panda turns about the flange axis, which passes through the tool point, so its
# failure costs nothing; a locked base joint only rotates the rest of the workspace,
# which the method exploits.
#
# On cells of 15 cm the general method reports an FTW of about 0.2 m³, but every one of
# those cells lies on the FTW's boundary: the number *is* the boundary band, the
# over-estimate described above, not a volume the arm is sure to reach. On 10 cm cells
# it shrinks to less than half, again all boundary; on 5 cm cells it is empty
# (docs/workspace_benchmark.md). The Panda with its physical limits has **no**
# failure-tolerant workspace: some lock of joint 4, the elbow (notebook 3's worst joint),
# cuts off every point.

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
# ## Probability of task completion
#
# Joints fail independently with probability p_i during the task and lock at an
# unknown angle. A point is completed if no joint fails, or if one fails and the point
# is tolerant to it: P(x) = prod(1 - p) + sum over tolerated joints k of
# p_k prod_{j != k}(1 - p_j).

# %%
cm = completion_probability(good, 0.05)
cm.plot(workdir / "completion_planar3r.png")
display(Image(filename=workdir / "completion_planar3r.png"))
print(f"P over W: mean {cm.mean:.4f}, min {cm.minimum:.4f}")

# %%
# the numbers this notebook teaches
assert full.ftw_measure == 0.0 and full.w_measure > 27
assert good.ftw_measure > max(random_areas) and 0.3 < good.share < 0.4
# the sampled method over-estimates by at most its boundary band, less on finer cells
for ws in (coarse, fine):
    assert exact.ftw_measure - exact.band <= ws.ftw_measure <= exact.ftw_measure + ws.band
assert abs(fine.ftw_measure - exact.ftw_measure) <= abs(coarse.ftw_measure - exact.ftw_measure)
assert abs(fine.ftw_measure - exact.ftw_measure) < 0.03 * exact.ftw_measure
# the Panda: what the sampled method reports is boundary band only, shrinking with the cells
for ws in pw.values():
    assert ws.method == "sampled" and ws.ftw_measure == ws.band
    assert not np.any(ws.ftw & ~ws.grid.boundary(ws.ftw))  # no interior cell
    assert ws.tolerant_measure(("panda_joint4",)) == ws.ftw_measure  # the elbow decides
assert pw[0.10].ftw_measure < 0.5 * pw[0.15].ftw_measure
# completion: P = 0.95^3 where no failure is tolerated, + 3 p (1-p)^2 on the FTW
assert abs(cm.minimum - 0.95**3) < 1e-12
assert abs(cm.probability[good.ftw].min() - (0.95**3 + 3 * 0.05 * 0.95**2)) < 1e-12
print("notebook 7: all checks passed")
