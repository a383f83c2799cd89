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

# %%
import math

import numpy as np
import matplotlib.pyplot as plt

import ftpin
from ftpin.workspace import (
    completion_probability,
    failure_tolerant_workspace,
)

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
# the limits that maximise the FTW: random multi-start, then a Nelder-Mead polish. For
# the equal-link 3R it finds symmetric limits of about +-16 deg, +-109 deg and +-113 deg.
# The search takes minutes; here we evaluate its result and compare it with random
# limits.

# %%
best = {"joint1": (-0.2867, 0.2867), "joint2": (-1.9053, 1.9089), "joint3": (-1.9667, 1.9657)}
opt = failure_tolerant_workspace(arm, best, resolution=0.04)
print(opt.summary())
opt.plot("ftw_planar3r.png", force=True)

rng = np.random.default_rng(0)
random_areas = []
for _ in range(20):
    lim = {}
    for j in arm.joint_names:
        a, b = np.sort(rng.uniform(-math.pi, math.pi, 2))
        lim[j] = (a, b)
    random_areas.append(failure_tolerant_workspace(arm, lim, resolution=0.08, w_area=False).ftw_measure)
print("random limits: best %.3f m^2, median %.3f m^2" % (max(random_areas), np.median(random_areas)))

# %% [markdown]
# ![FTW](ftw_planar3r.png)
#
# ## Two methods that check each other
#
# The planar 3R has closed forms (each W_k(theta) is an annulus); any other arm uses
# the general method: task-space cells hit by joint-space samples, lock angles cut into
# bins. Its lock-angle tables count every cell that *meets* a set, an over-estimate by
# part of the boundary band that shrinks with the cell size.

# %%
coarse = failure_tolerant_workspace(arm, best, resolution=0.08, method="sampled")
fine = failure_tolerant_workspace(arm, best, resolution=0.04, method="sampled")
exact = opt
print("exact %.3f, sampled 8 cm %.3f, 4 cm %.3f m^2" % (
    exact.ftw_measure, coarse.ftw_measure, fine.ftw_measure))

# %% [markdown]
# ## The Panda
#
# The same call works for any URDF; for a 3-D task the measure is a volume. Joint 7 of
# the Panda turns about the flange axis, which passes through the tool point, so its
# failure costs nothing; a locked base joint only rotates the rest of the workspace,
# which the method exploits.

# %%
panda = ftpin.Arm.from_example("panda")
pw = failure_tolerant_workspace(panda, resolution=0.15)
print(pw.summary())

# %% [markdown]
# ## Probability of task completion
#
# Joints fail independently with probability p_i during the task and lock at an
# unknown angle. A point is completed if no joint fails, or if one fails and the point
# is tolerant to it: P(x) = prod(1 - p) + sum over tolerated joints k of
# p_k prod_{j != k}(1 - p_j).

# %%
cm = completion_probability(opt, 0.05)
cm.plot("completion_planar3r.png", force=True)
print("P over W: mean %.4f, min %.4f" % (cm.mean, cm.minimum))

# %% [markdown]
# ![completion](completion_planar3r.png)

# %%
# the numbers this notebook teaches
assert full.ftw_measure == 0.0 and full.w_measure > 27
assert opt.ftw_measure > 3.3 and 0.3 < opt.share < 0.4
assert opt.ftw_measure > max(random_areas)
assert abs(fine.ftw_measure - exact.ftw_measure) <= abs(coarse.ftw_measure - exact.ftw_measure)
assert abs(fine.ftw_measure - exact.ftw_measure) < 0.03 * exact.ftw_measure
assert pw.method == "sampled" and 0 < pw.share < 1
assert abs(cm.minimum - 0.95**3) < 1e-12
assert abs(cm.probability[opt.ftw].min() - (0.95**3 + 3 * 0.05 * 0.95**2)) < 1e-12
print("notebook 7: all checks passed")
