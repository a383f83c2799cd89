"""Build the tutorial notebooks from the cell sources kept here.

Usage (from the repository root)::

    python notebooks/_build.py            # (re)write every notebook, outputs stripped
    python notebooks/_build.py 01 02      # only those
    python -m pytest --nbmake notebooks/01_measures.ipynb   # execute one

The notebooks are generated, so edit the cells here, not in Jupyter. They are written with no
outputs and no execution counts (``tests/test_notebooks_clean.py`` checks this).
"""

# Cell sources are notebook text (markdown formulas, plotting code) kept as string literals;
# their lines follow the notebook, not the module, hence no line-length rule here.
# ruff: noqa: E501

from __future__ import annotations

import sys
import textwrap
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

__all__ = ["NOTEBOOKS", "build", "main"]

HERE = Path(__file__).resolve().parent
Cell = tuple[str, str]


def md(text: str) -> Cell:
    """A markdown cell (dedented)."""
    return ("md", textwrap.dedent(text).strip("\n"))


def code(text: str) -> Cell:
    """A code cell (dedented)."""
    return ("code", textwrap.dedent(text).strip("\n"))


# The dissertation's chapter-6 planar 3R (unit links, 10 kg uniform thin rods, joints about z),
# built inline in every notebook that needs it: notebooks import nothing from tests/.
PLANAR_URDF = code(
    '''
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
        return "\\n".join(parts)


    arm = ftpin.Arm.from_urdf(planar_urdf(), tip="tool")
    print(arm, arm.joint_names)
    '''
)

DRAW_PLANAR = code(
    '''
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
    '''
)


# ---------------------------------------------------------------------------- 01
NB01: list[Cell] = [
    md(
        """
        # 1 · Measuring fault tolerance: manipulability, relative manipulability, worst case

        A robot arm working where nobody can repair it (a reactor, orbit, the deep sea) must
        keep doing its job when a joint fails. A common failure is a **locked joint**: the
        motor or its sensor fails and the brake holds the joint still. This notebook
        teaches the *local* measures that say how much of the arm's dexterity survives such a
        failure, on the example the dissertation uses throughout its chapter 6: a planar
        arm with three revolute joints and unit links, tracking the tool's position (vx, vy).

        You will learn

        1. the manipulability *w* (4.1) and why a locked joint deletes a Jacobian column (4.3);
        2. the relative manipulability index ρ (4.4), its null-space form (4.30), (4.33), (4.34);
        3. the identity (4.36) and the worst-case bound (4.37) that make *optimal* fault
           tolerance a well-posed design target;
        4. the configuration-space maps of the dissertation's Figures 6.3, 6.4 and 6.10–6.13;
        5. why the condition number and *w* are poor fault-tolerance measures (§6.4.4) and
           ρ is not (units and frames).

        Equation numbers are those of the dissertation (chapters 4 and 6); `docs/theory.md` in
        the repository summarises the math, with ftpin's corrections to the dissertation. Everything below is computed by ftpin from Pinocchio, and
        the last cell checks the numbers the text teaches against closed forms.
        """
    ),
    code(
        """
        import math

        import matplotlib.pyplot as plt
        import numpy as np
        import pinocchio as pin

        import ftpin
        from ftpin import indices as ix
        from ftpin.analysis.maps import configuration_map

        %matplotlib inline
        np.set_printoptions(precision=4, suppress=True)
        """
    ),
    md(
        """
        ## 1.1 The arm

        Links of length l₁ = l₂ = l₃ = 1 m along x, joints about z. The tool position (6.8) is

        x = l₁c₁ + l₂c₁₂ + l₃c₁₂₃,  y = l₁s₁ + l₂s₁₂ + l₃s₁₂₃  (c₁₂ = cos(θ₁+θ₂), …)

        so the 2 × 3 Jacobian is (6.10)

        J = [[−l₁s₁ − l₂s₁₂ − l₃s₁₂₃, −l₂s₁₂ − l₃s₁₂₃, −l₃s₁₂₃], [l₁c₁ + l₂c₁₂ + l₃c₁₂₃, l₂c₁₂ + l₃c₁₂₃, l₃c₁₂₃]].

        ftpin reads any URDF; this one is written inline (the links are 10 kg uniform thin rods,
        which notebook 2 needs). The task `"vx,vy"` selects the two rows of the tool's linear
        velocity: m = 2 task dimensions, n = 3 joints, **r = n − m = 1 degree of redundancy**.
        """
    ),
    PLANAR_URDF,
    md(
        """
        At the dissertation's configuration (6.13), θ = (0°, 30°, −60°), (6.10) gives (6.14):
        J = [[0, 0, ½], [1 + √3, √3, √3/2]]. Pinocchio agrees:
        """
    ),
    code(
        """
        q613 = np.radians([0.0, 30.0, -60.0])
        J = arm.jacobian(q613, task="vx,vy")
        s3 = math.sqrt(3.0)
        J614 = np.array([[0.0, 0.0, 0.5], [1 + s3, s3, s3 / 2]])
        print(J)
        print("max |J - (6.14)| =", np.abs(J - J614).max())
        """
    ),
    DRAW_PLANAR,
    md(
        """
        ## 1.2 Manipulability (4.1)

        Yoshikawa's manipulability w(J) = √det(J Jᵀ) = σ₁σ₂⋯σₘ is the product of the singular
        values of J: up to a constant it is the area (volume) of the **manipulability ellipse**
        {J θ̇ : ‖θ̇‖ ≤ 1}, the tool velocities reachable with unit joint speed. It is 0 exactly at
        a singular configuration. For r = 1 it also equals the length of the *canonical* null
        vector whose components are signed maximal minors of J (4.25), (4.27): w(J) = ‖n_J‖.
        For the planar 3R the cross product of the two rows gives it (6.11), (6.12):

        n_J = (s₃, −s₃ − s₂₃, s₂ + s₂₃)  (unit links).
        """
    ),
    code(
        """
        def n_closed_form(t2, t3):
            # (6.12): canonical null vector of the unit-link planar 3R (theta1 plays no role)
            return np.array([np.sin(t3), -np.sin(t3) - np.sin(t2 + t3), np.sin(t2) + np.sin(t2 + t3)])


        nJ = n_closed_form(q613[1], q613[2])
        print("n_J (6.15)           :", nJ, " J n_J =", J @ nJ)
        print("w = sqrt(det J J^T)  :", ix.manipulability(J))
        print("sigma_1 * sigma_2    :", np.prod(ix.singular_values(J)))
        print("||n_J||  (4.27)      :", np.linalg.norm(nJ))
        """
    ),
    md(
        """
        ## 1.3 A locked joint deletes a column: reduced and relative manipulability

        When joint i locks, θ̇ᵢ = 0 and the tool moves with ⁱJ, the Jacobian with column i
        removed. Its manipulability is the **reduced manipulability** wᵢ(J) = w(ⁱJ) (4.3); for f
        simultaneous failures delete f columns. Since wᵢ depends on units and on how dexterous
        the arm was to begin with, the dissertation uses the **relative manipulability index** (4.4)

        ρᵢ = wᵢ(J) / w(J) ∈ [0, 1].

        ρ = 0 means the failure is *fault-intolerant* at this configuration: the tool can no
        longer move in every task direction. ρ = 1 means losing the joint costs nothing: the
        others span every task direction as well as before (the joint only added self-motion).
        For r = 1 the reduced manipulabilities are the components of the canonical null vector,
        wᵢ = |nᵢ| (4.26), hence (4.30)

        ρᵢ = |n̂ᵢ|,  n̂ = n_J / ‖n_J‖.

        At (6.13), n_J ∝ (−√3/2, (1+√3)/2, 0) (6.15): the third component is zero, so **locking
        joint 3 there is fatal** (Figure 6.2). `ftpin.analyze` computes every index at once:
        """
    ),
    code(
        """
        report = ftpin.analyze(arm, q613, task="vx,vy", failures=1)
        print(report)
        rho = np.array([report.failure(locked=[j]).relative_manipulability for j in arm.joint_names])
        print("rho from the report :", rho)
        print("|n_J| / ||n_J||     :", np.abs(nJ) / np.linalg.norm(nJ))
        print("w(J without column i) / w(J):",
              [ix.manipulability(np.delete(J, i, axis=1)) / ix.manipulability(J) for i in range(3)])
        """
    ),
    md(
        """
        The picture: the arm at (6.13), its manipulability ellipse at the tool, and the
        "ellipse" left after each locked failure (the image of the unit disc under ⁱJ).
        Locking joint 3 collapses it to a segment: the tool can only move along one line.
        """
    ),
    code(
        """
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
        """
    ),
    md(
        """
        ## 1.4 ρ depends only on the null space: identity (4.36) and bound (4.37)

        Let N be an n × r matrix whose columns are an orthonormal basis of null(J). Then for any
        set S of locked joints (4.33), (4.34)

        ρ_S = w(N_S) = √det(P_N[S, S]),  P_N = N Nᵀ = I − J⁺J,

        where N_S holds the rows S of N: **ρ is a property of the null space alone** (ftpin
        computes it this way, from a QR null-space basis, never as a ratio of tiny
        determinants). Summing principal minors of the projector P_N gives the identity (4.36)

        Σ_{|S| = f} ρ_S² = C(r, f),

        and since a minimum is at most the mean, the **worst case is bounded** (4.37):

        min_{|S| = f} ρ_S ≤ √(C(r, f) / C(n, f)).

        For the planar 3R (r = 1, f = 1) the bound is 1/√3 ≈ 0.5774, reached exactly when the
        three null-vector components have equal magnitude, i.e. when θ₂ + θ₃ = kπ (§6.4.1).
        An arm is **optimally (equally) fault tolerant** when every ρ_S attains the bound; this
        is the design target of notebooks 4–6.
        """
    ),
    code(
        """
        print("sum rho_i^2 at (6.13):", np.sum(rho**2), "  C(r, f) =", math.comb(1, 1))
        print("bound (4.37) for n=3, m=2, f=1:", ix.worst_case_bound(3, 2, 1), "= 1/sqrt(3) =", 1 / s3)
        q_opt = np.radians([0.0, 70.0, -70.0])          # theta2 + theta3 = 0
        wc_opt = ix.worst_case(arm.jacobian(q_opt, "vx,vy"), 1)
        print("at (0, 70, -70) deg: every rho_i =", wc_opt.all_values, " worst =", wc_opt.value)

        # the projector form (4.34), by hand
        N = ix.null_space(J)                               # (3, 1), orthonormal
        P = np.eye(3) - np.linalg.pinv(J) @ J              # I - J^+ J
        print("N N^T == I - J^+ J:", np.allclose(N @ N.T, P), "  diag P_N =", np.diag(P))
        """
    ),
    md(
        """
        ## 1.5 Maps over the joint space (Figures 6.3, 6.4, 6.10–6.13)

        By (6.12) none of these measures depends on θ₁ (rotating the whole arm about its base
        rotates J but keeps its null space and singular values), so the dissertation draws them over
        (θ₂, θ₃). `ftpin.analysis.maps.configuration_map(arm, index, joints, ...)` evaluates any
        index on a grid over two joints with the others fixed (batched Pinocchio calls and
        batched index math); `ftpin map` does the same from the command line and saves the
        plot and the raw grid. A 121 × 121 grid over (θ₂, θ₃), θ₁ = 0:
        """
    ),
    code(
        """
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
        """
    ),
    code(
        """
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
        """
    ),
    md(
        """
        Read the maps:

        * **Fig. 6.4** (min ρ) is brightest, 1/√3, on the dashed lines θ₂ + θ₃ = kπ: the optimally
          fault-tolerant postures. It is zero on the lines where a component of (6.12) vanishes:
          θ₃ = 0 or ±180° (joint 1 becomes useless), θ₃ + θ₂/2 = kπ (joint 2) and
          θ₂ + θ₃/2 = kπ (joint 3). At θ₂ = θ₃ = 0 (arm stretched) J is singular and ρ undefined.
        * **Fig. 6.3** (min wᵢ) has the same zero set but mixes in the overall dexterity w.
        * **Figs. 6.11 / 6.13**: the condition number blows up and w vanishes only at the nine
          singular postures with θ₂, θ₃ ∈ {0, ±180°} (links stretched or folded); neither says
          anything about *which* joint's failure hurts.

        The surface view of the dissertation's mesh plots (Figs. 6.10 and 6.12):
        """
    ),
    code(
        """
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
        """
    ),
    md(
        """
        ## 1.6 Why not the condition number? Why not w? (§6.4.4, §6.5)

        The condition number C(J) = σ_max/σ_min (6.7) is a fine *dexterity* measure (C = 1 is
        isotropic), but it can **improve** after a failure. The dissertation's example:
        J = [[1, 0, 1], [0, 1, 1]] has C = √3; lock joint 3 and ³J = I has C = 1, the best
        possible, although the arm lost a joint and w dropped from √3 to 1 (ρ₃ = 1/√3).
        """
    ),
    code(
        """
        Jc = np.array([[1.0, 0.0, 1.0], [0.0, 1.0, 1.0]])
        print("C(J) =", ix.condition_number(Jc), "  C(J without column 3) =",
              ix.condition_number(Jc[:, :2]))
        print("w(J) =", ix.manipulability(Jc), "  w_3 =", ix.reduced_manipulability(Jc, 2),
              "  rho_3 =", ix.relative_manipulability(Jc, 2))
        """
    ),
    md(
        """
        w, σ_min and C also depend on **units**: write the link lengths in millimetres and the
        linear rows of J grow by 1000 while an angular row would not. ρ is a ratio of two
        manipulabilities of the *same* arm, a function of null(J) only, so it is unit- and
        frame-free (§6.5): left-multiplying J by any invertible matrix (a change of units, of
        task frame, or a mix of both) leaves null(J), hence every ρ, unchanged. A four-joint
        planar arm tracking position *and* orientation (vx, vy, wz; r = 1) shows it:
        """
    ),
    code(
        """
        q4 = np.radians([10.0, 40.0, -70.0, 50.0])
        rows = []
        for unit, scale in (("m", 1.0), ("mm", 1000.0)):
            arm4 = ftpin.Arm.from_urdf(planar_urdf(lengths=(scale,) * 4), tip="tool")
            J4 = arm4.jacobian(q4, task="vx,vy,wz")
            rows.append((unit, ix.manipulability(J4), ix.condition_number(J4),
                         ix.relative_manipulabilities(J4, 1)))
            print(f"lengths in {unit:2}: w = {rows[-1][1]:12.4f}   C = {rows[-1][2]:10.2f}   rho_i = {rows[-1][3]}")
        """
    ),
    md(
        """
        ## Summary

        * A locked joint deletes a Jacobian column; ρ_S = w_S / w measures the dexterity that
          survives, and ρ_S = 0 flags a fault-intolerant posture.
        * ρ_S depends only on null(J): ρ_S² = det P_N[S, S]; for r = 1, ρᵢ = |n̂ᵢ|.
        * Σ_S ρ_S² = C(r, f), so the worst case is at most √(C(r, f)/C(n, f)); the planar 3R
          reaches 1/√3 exactly on θ₂ + θ₃ = kπ.
        * The condition number can improve after a failure; w, σ_min and C depend on units; ρ
          does not.

        Next: notebook 2 asks what changes when the failed joint is not held by a brake but
        swings free, and corrects a formula of the source along the way.

        ### Checks
        The last cell asserts the numbers taught above against closed forms: (6.14), (6.15),
        (4.27), (4.30), (4.36), (4.37), the maps against (6.12) on the whole grid, and §6.4.4.
        """
    ),
    code(
        """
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
        """
    ),
]


# ---------------------------------------------------------------------------- 02
NB02: list[Cell] = [
    md(
        """
        # 2 · Locked versus free-swinging failures: dynamic indices

        Notebook 1 assumed a failed joint is **locked** by its brake. Without a brake (or when
        the brake fails too) the joint becomes **free-swinging**: it carries zero torque and
        moves however the rest of the arm drives it. Kinematics cannot tell these apart, but
        the dynamics can: the same configuration may be harmless with a locked joint and fatal
        with a free one. This notebook teaches

        1. the dynamic manipulability d = w(J H⁻¹) (4.8) and its meaning (tool accelerations per
           unit torque);
        2. the free-swinging index (4.19)–(4.20) and the dissertation's example (6.21)–(6.25) where a free
           joint 3 is fatal and a locked one is not;
        3. **the locked-joint index: the published formula (4.10) versus the physical one**
           implied by the equation of motion (4.7) (docs/theory.md §3), and a Pinocchio simulation that
           decides which one the dynamics obey;
        4. the maps of Figures 6.6–6.9.

        Reading time about 15 minutes; equation numbers are those of the dissertation (chapters 4, 6).
        """
    ),
    code(
        """
        import math

        import matplotlib.pyplot as plt
        import numpy as np
        import pinocchio as pin

        import ftpin
        from ftpin import indices as ix
        from ftpin.analysis.maps import configuration_map

        %matplotlib inline
        np.set_printoptions(precision=4, suppress=True)
        """
    ),
    md(
        """
        ## 2.1 Equations of motion with failed joints

        The arm obeys H(θ) θ̈ + b(θ, θ̇) = τ (4.5), H the n × n joint-space inertia (symmetric
        positive definite), b the Coriolis, centrifugal and gravity torques. Split the joints
        into active ones A and passive ones P.

        * **Free-swinging** P: their torque is zero, so (4.6)
          [[H_AA, H_AP], [H_PA, H_PP]] [θ̈_A; θ̈_P] + [b_A; b_P] = [τ_A; 0]:
          the passive joints accelerate too, θ̈ = H⁻¹(τ − b) with τ_P = 0.
        * **Locked** P: θ̇_P = θ̈_P = 0, their rows become brake reactions, and what remains is
          (4.7)  **H_AA θ̈_A + b_A = τ_A**: the arm *is* the smaller arm with inertia H_AA.

        At rest (b = 0 here: zero velocity, and gravity along −z does no work on a horizontal
        planar arm), unit joint torques produce tool accelerations ẍ = J H⁻¹ τ. Yoshikawa's
        **dynamic manipulability** d = w(J H⁻¹) (4.8) measures that acceleration ellipse;
        Theorem 2 writes it as d = w(J) w(Nᵀ H) / det H (4.9).
        """
    ),
    PLANAR_URDF,
    md(
        """
        ## 2.2 The inertia matrix: Pinocchio's CRBA against the dissertation's (6.16)

        With uniform rods (rᵢ = lᵢ/2, Iᵢ = m l²/12, m = 10 kg) the dissertation derives (6.16)

        H = [[40 + 30c₂ + 10c₃ + 10c₂₃, 50/3 + 15c₂ + 10c₃ + 5c₂₃, 10/3 + 5c₃ + 5c₂₃],
             [·, 50/3 + 10c₃, 10/3 + 5c₃], [·, ·, 10/3]]

        and det H (6.17) = 250 (112/27 − 3c₂² − 7/3 c₃² − 4/3 c₂₃² + 3 c₂c₃c₂₃). (The printed
        h₂₂ of (6.16) reads 50/3 + 15c₃; the dissertation's own coefficients give a₂ + a₃ + 2b₃c₃ =
        50/3 + 10c₃, which is also what its (6.22) and Pinocchio's CRBA give.) At (6.21),
        θ = (0°, 0°, 60°), it is (6.22): H = (5/6)[[96, 47, 10], [47, 26, 7], [10, 7, 4]].
        """
    ),
    code(
        """
        def H_closed_form(t2, t3):
            c2, c3, c23 = np.cos(t2), np.cos(t3), np.cos(t2 + t3)
            h11 = 40 + 30 * c2 + 10 * c3 + 10 * c23
            h12 = 50 / 3 + 15 * c2 + 10 * c3 + 5 * c23
            h13 = 10 / 3 + 5 * c3 + 5 * c23
            h22 = 50 / 3 + 10 * c3
            h23 = 10 / 3 + 5 * c3
            h33 = 10 / 3 + 0 * c2
            return np.array([[h11, h12, h13], [h12, h22, h23], [h13, h23, h33]])


        def detH_closed_form(t2, t3):     # (6.17)
            c2, c3, c23 = np.cos(t2), np.cos(t3), np.cos(t2 + t3)
            return 250 * (112 / 27 - 3 * c2**2 - 7 / 3 * c3**2 - 4 / 3 * c23**2 + 3 * c2 * c3 * c23)


        q621 = np.radians([0.0, 0.0, 60.0])
        H = arm.inertia(q621)
        H622 = 5 / 6 * np.array([[96.0, 47, 10], [47, 26, 7], [10, 7, 4]])
        print(H)
        print("max |H - (6.22)| =", np.abs(H - H622).max(), "   det H =", np.linalg.det(H),
              "  (6.17):", detH_closed_form(q621[1], q621[2]))
        """
    ),
    md(
        """
        ## 2.3 Free joint 3 is fatal, locked joint 3 is not (6.21)–(6.25)

        At (6.21) the Jacobian is (6.23) J = ½[[−√3, −√3, −√3], [5, 3, 1]] and the canonical null
        vector (6.24) n_J = (√3/2)(1, −2, 1). Kinematically every joint is redundant here:
        ρ₃ = |n̂₃| = 1/√6 ≠ 0, so **locking** joint 3 leaves full control of the tool.

        A **free** joint i is different. The tool acceleration is J H⁻¹ τ with τᵢ = 0, so the
        reachable accelerations are spanned by the columns of J H⁻¹ other than i:
        d^u_i = w((J H⁻¹) without column i) (4.19). The null space of J H⁻¹ is spanned by H n_J,
        so for r = 1 (4.20)

        d^u_i = |(H n_J)ᵢ| / det H.

        Here (6.25) H n_J = 5√3 (1, 1/6, 0): its third component vanishes, so with joint 3
        swinging free **the tool loses a direction of acceleration** (Figure 6.5): the torque
        the two active joints must apply to move the tool along it would also swing joint 3.
        """
    ),
    code(
        """
        s3 = math.sqrt(3.0)
        J = arm.jacobian(q621, task="vx,vy")
        n624 = s3 / 2 * np.array([1.0, -2.0, 1.0])
        print("J (6.23):\\n", J)
        print("J n_J =", J @ n624, "   H n_J =", H @ n624, " (6.25): 5 sqrt3 (1, 1/6, 0) =",
              5 * s3 * np.array([1, 1 / 6, 0]))

        report = ftpin.analyze(arm, q621, task="vx,vy", failures=1)
        print(report)
        """
    ),
    md(
        """
        The acceleration ellipses make it visible: unit-norm torques on the active joints,
        pushed through the equations of motion. With joint 3 locked the ellipse keeps its two
        dimensions; with joint 3 free it collapses to a segment.
        """
    ),
    DRAW_PLANAR,
    code(
        """
        Hinv = np.linalg.inv(H)
        M_full = J @ Hinv                                    # all joints active
        M_free3 = (J @ Hinv)[:, :2]                          # tau_3 = 0
        M_lock3 = J[:, :2] @ np.linalg.inv(H[:2, :2])        # (4.7): H_AA qdd_A = tau_A

        fig, axes = plt.subplots(1, 3, figsize=(14, 4.2), sharex=True, sharey=True)
        cases = [(M_full, (), f"intact: d = {ix.dynamic_manipulability(J, H):.5f}"),
                 (M_lock3, (2,), f"joint 3 locked: d = {ix.dynamic_locked(J, H, 2):.5f}"),
                 (M_free3, (2,), f"joint 3 free: d = {ix.dynamic_free(J, H, 2):.2g}")]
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
        """
    ),
    md(
        """
        ## 2.4 The locked-joint index: the published formula and the physical one

        The dissertation defines the locked-joint dynamic index by deleting the locked rows and columns
        of the **inverse** inertia (4.10), (4.11), (6.5):

        published:  d^l_L = w(J_A (H⁻¹)_AA),  for one joint and na = m: wᵢ(J) hᵢᵢ / det H (4.14).

        But its own equation of motion for locked joints (4.7) is H_AA θ̈_A = τ_A − b_A, which
        gives the tool accelerations ẍ = J_A (H_AA)⁻¹ τ_A, i.e.

        physical:  d^l_L = w(J_A (H_AA)⁻¹),

        with H_AA the inertia with the locked rows and columns deleted: exactly the inertia of
        the Pinocchio model with L locked (`buildReducedModel` + `crba`). The two are not the
        same matrix: (H⁻¹)_AA = (H_AA − H_AL H_LL⁻¹ H_LA)⁻¹ is the inverse of a Schur complement.
        For one locked joint with na = m both are scalars times |det J_A|:

        published = |det J_A| · h_LL / det H,  physical = |det J_A| / det H_AA,

        so published / physical = h_LL (H⁻¹)_LL ≥ 1 (Cauchy–Schwarz in the inner product of the
        SPD matrix H): **for a single locked joint the published formula always overstates the
        locked arm's dynamic dexterity**. At (6.21) with
        joint 3 locked: published 0.011765 (the dissertation's (6.20)), physical 0.004345. ftpin reports
        the physical one as `dynamic_locked` and keeps the published one as
        `dynamic_locked_published` so the dissertation's figures can still be reproduced.
        """
    ),
    code(
        """
        f3 = report.failure(locked=["joint3"])
        detJA = abs(np.linalg.det(J[:, :2]))
        print("published  w(J_A (H^-1)_AA) =", f3.dynamic_locked_published,
              "  closed form |det J_A| h33 / det H =", detJA * H[2, 2] / np.linalg.det(H))
        print("physical   w(J_A (H_AA)^-1) =", f3.dynamic_locked,
              "  closed form |det J_A| / det H_AA =", detJA / np.linalg.det(H[:2, :2]))
        print("ratio =", f3.dynamic_locked_published / f3.dynamic_locked,
              " = h33 (H^-1)_33 =", H[2, 2] * Hinv[2, 2])
        """
    ),
    md(
        """
        ## 2.5 Which one do the dynamics obey? Ask the simulator

        Two independent experiments, neither of which uses the index formulas:

        **(a) The reduced model.** `arm.locked(["joint3"], q)` builds the arm with joint 3 fixed
        by `pinocchio.buildReducedModel`. Pinocchio's articulated-body algorithm `aba` gives
        its joint accelerations for any torque. Feeding unit torques around the circle
        ‖τ_A‖ = 1 and mapping the accelerations to the tool traces the true acceleration
        ellipse of the locked arm; its area is π · d.

        **(b) A brake in the full model.** Keep all three joints and let a stiff, damped brake
        hold joint 3: τ₃ = −K(θ₃ − θ₃⁰) − D θ̇₃. Integrate the full model with `aba` under a
        constant torque on joints 1, 2. As K grows the brake holds better, and the tool's
        acceleration converges to what a locked joint really gives.
        """
    ),
    code(
        """
        locked_arm = arm.locked(["joint3"], q621)
        mdl, dat = locked_arm.model, locked_arm.model.createData()
        q_red = locked_arm.to_pinocchio(locked_arm.q_ref)
        v0 = np.zeros(mdl.nv)
        J_A = locked_arm.jacobian(locked_arm.q_ref, "vx,vy")            # = J[:, :2]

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
        qdd_free = np.column_stack([pin.aba(arm.model, full_dat, q_full, v_full, np.r_[e, 0.0]) for e in np.eye(2)])
        print("aba, full model, tau_3 = 0: qdd_A per unit tau_A =\\n", qdd_free[:2], "\\n(H^-1)_AA =\\n", Hinv[:2, :2])
        print("  ... and joint 3 does move: qdd_3 per unit tau_A =", qdd_free[2])

        t = np.linspace(0, 2 * np.pi, 73)
        taus = np.column_stack([np.cos(t), np.sin(t)])
        acc = np.array([tool_acc_locked(tau) for tau in taus])
        M_pub = J[:, :2] @ Hinv[:2, :2]
        fig, ax = plt.subplots(figsize=(6, 5))
        for M, style, label in [(M_lock3, "-", "physical  J_A (H_AA)^-1"), (M_pub, "--", "published J_A (H^-1)_AA")]:
            E = ellipse(M, np.zeros(2))
            ax.plot(E[:, 0], E[:, 1], style, lw=2, label=f"{label}: area/pi = {abs(np.linalg.det(M)):.6f}")
        ax.plot(acc[:, 0], acc[:, 1], "k.", label="aba, reduced model (joint 3 locked)")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="lower left")
        ax.set_title("Tool accelerations [m/s^2] for unit torques on joints 1, 2", fontsize=10)
        plt.show()
        """
    ),
    code(
        """
        # (b) the full 3-joint model with a stiff brake on joint 3, integrated with aba
        full, fdat = arm.model, arm.model.createData()
        tau_A = np.array([1.0, -0.5])                                   # constant torque [N m]
        acc_true = tool_acc_locked(tau_A)

        def simulate_brake(K, T=0.05, dt=2e-5):
            D = 2.0 * math.sqrt(K * H[2, 2])                             # about critically damped
            q, v = q621.copy(), np.zeros(3)
            vt = []
            for _ in range(round(T / dt)):
                tau = np.array([tau_A[0], tau_A[1], -K * (q[2] - q621[2]) - D * v[2]])
                a = pin.aba(full, fdat, arm.to_pinocchio(q), v, tau)
                v = v + dt * a                                            # semi-implicit Euler
                q = q + dt * v
                vt.append(arm.jacobian(q, "vx,vy") @ v)
            return np.array(vt), dt

        brakes = {}
        for K in (1e2, 1e4, 1e6):
            vt, dt = simulate_brake(K)
            brakes[K] = vt[-1] / (len(vt) * dt)                            # mean tool acceleration
            print(f"brake K = {K:8.0e} N m/rad: mean tool acceleration over 50 ms = {brakes[K]}")
        print("reduced model (locked) aba  :", acc_true)
        print("published model J_A (H^-1)_AA tau_A:", M_pub @ tau_A)
        print("joint 3 free (tau_3 = 0)    :", M_free3 @ tau_A)
        """
    ),
    md(
        """
        Both experiments agree: the reduced model's accelerations fill the **physical** ellipse
        exactly, and a brake of growing stiffness converges to them, not to the published
        prediction. What does the published formula describe, then? (H⁻¹)_AA τ_A is the
        active joints' acceleration when joint 3 has zero torque, i.e. swings free (`aba` on the
        full model with τ₃ = 0 returns exactly that, and a non-zero θ̈₃); pairing it with J_A
        pretends at the same time that joint 3 does not move. It is a mixture of the
        free and the locked arm that no physical arm realises.

        ## 2.6 Maps over (θ₂, θ₃): Figures 6.6–6.9

        The dissertation draws the joint-3 indices over (θ₂, θ₃) (θ₁ plays no role). With r = 1 and the
        canonical null vector (6.12), (4.20) gives the free index (the dissertation's (6.19); its
        preceding sentence says "locked", but the superscript u and the formula are the free
        case)

        d^u_3 = |s₂| / (50 (112/9 − 9c₂² − 7c₃² − 4c₂₃² + 9c₂c₃c₂₃)) = (5/3)|s₂| / det H,

        and the published locked index (6.20) d^l_3 = |s₂ + s₂₃| / (25 (…)) = h₃₃ |n₃| / det H.
        The physical one is |n₃| / det H_AA with H_AA the upper-left 2 × 2 block of (6.16).
        """
    ),
    code(
        """
        def planar_map(index):
            return configuration_map(arm, index, ["joint2", "joint3"], grid=121, x_range=(-math.pi, math.pi),
                                     y_range=(-math.pi, math.pi), q=np.zeros(3), task="vx,vy", progress=False)


        m_free = planar_map("dynamic_free:joint3")                          # Fig. 6.6 / 6.7
        d_free, d_pub, d_phys = (m_free.values, planar_map("dynamic_locked_published:joint3").values,
                                 planar_map("dynamic_locked:joint3").values)   # Fig. 6.8 / 6.9, physical
        deg = np.degrees(m_free.x)
        T2, T3 = np.meshgrid(m_free.x, m_free.y)                            # values[i, j] at (x[j], y[i])

        fig = plt.figure(figsize=(15, 9))
        panels = [(d_free, "Fig. 6.6/6.7  joint 3 free  d^u_3"),
                  (d_pub, "Fig. 6.8/6.9  joint 3 locked, published (6.20)"),
                  (d_phys, "joint 3 locked, physical  w(J_A (H_AA)^-1)")]
        for k, (Z, title) in enumerate(panels):
            ax = fig.add_subplot(2, 3, k + 1, projection="3d")
            ax.plot_surface(np.degrees(T2), np.degrees(T3), Z, cmap="viridis", rstride=3, cstride=3, lw=0)
            ax.set_title(title, fontsize=9)
            ax2 = fig.add_subplot(2, 3, k + 4)
            cs = ax2.contourf(deg, deg, Z, levels=20, cmap="viridis")
            fig.colorbar(cs, ax=ax2)
            ax2.set_xlabel("theta2 [deg]")
            ax2.set_ylabel("theta3 [deg]")
        plt.tight_layout()
        plt.show()
        """
    ),
    md(
        """
        * **Free joint 3** (Figs. 6.6/6.7): zero on the lines θ₂ = 0 and θ₂ = ±180°, for *every*
          θ₃: a free-swinging joint 3 is fatal whenever links 1 and 2 are aligned.
        * **Locked joint 3** (Figs. 6.8/6.9): zero where s₂ + s₂₃ = 2 sin(θ₂ + θ₃/2) cos(θ₃/2) = 0,
          i.e. θ₃ = ±180° and θ₃ = 2kπ − 2θ₂: the kinematic zero set of ρ₃ (notebook 1).
        * The physical and the published maps have the same zeros (det H_AA > 0) but different
          heights; the ratio h₃₃ (H⁻¹)₃₃ ≥ 1 is plotted below.
        """
    ),
    code(
        """
        ratio = d_pub / np.where(d_phys > 0, d_phys, np.nan)
        fig, ax = plt.subplots(figsize=(6, 4.5))
        cs = ax.contourf(deg, deg, ratio, levels=20, cmap="magma")
        fig.colorbar(cs, ax=ax, label="published / physical")
        ax.plot(0, 60, "c*", ms=14, label="(6.21)")
        ax.legend()
        ax.set_xlabel("theta2 [deg]")
        ax.set_ylabel("theta3 [deg]")
        ax.set_title("How much (4.10) overstates the locked-joint index", fontsize=10)
        plt.show()
        print("ratio range over the grid:", np.nanmin(ratio), "to", np.nanmax(ratio))
        """
    ),
    md(
        """
        ## Summary

        * A free-swinging joint removes a column of J H⁻¹, not of J: the null space that matters
          is that of J H⁻¹, spanned by H n_J (4.20). At (6.21) a free joint 3 is fatal while a
          locked joint 3 is harmless.
        * The locked-joint dynamic index is w(J_A (H_AA)⁻¹), from (4.7); the dissertation's (4.10)
          w(J_A (H⁻¹)_AA) overstates it by h_LL (H⁻¹)_LL ≥ 1 for one locked joint. Pinocchio's
          `aba` on the reduced model, and a stiff brake in the full model, both follow the
          physical formula.

        ### Checks
        The final cell asserts (6.22), (6.17), (6.25), the two locked-joint values 0.011765 and
        0.004345, the simulations, and the maps against (6.19), (6.20) and (6.16) on the grid.
        """
    ),
    code(
        """
        # --- (6.22), (6.17): CRBA against the dissertation's closed-form inertia
        assert np.allclose(H, H622, atol=1e-9)
        assert math.isclose(np.linalg.det(H), detH_closed_form(0.0, math.radians(60)), rel_tol=1e-9)
        Qc = np.stack([np.zeros(T2.size), T2.ravel(), T3.ravel()], axis=1)[::37]     # CRBA vs (6.16)
        assert np.allclose(arm.inertia(Qc), np.moveaxis(H_closed_form(Qc[:, 1], Qc[:, 2]), (0, 1), (-2, -1)), atol=1e-9)
        # --- (6.23)-(6.25): free joint 3 fatal, locked joint 3 fine (rho_3 = 1/sqrt 6)
        assert np.allclose(J, 0.5 * np.array([[-s3, -s3, -s3], [5, 3, 1]]), atol=1e-12)
        assert np.allclose(H @ n624, 5 * s3 * np.array([1, 1 / 6, 0]), atol=1e-9)
        assert report.failure(free=["joint3"]).dynamic_free == 0.0
        assert report.failure(free=["joint3"]).fault_intolerant
        assert math.isclose(report.failure(locked=["joint3"]).relative_manipulability, 1 / math.sqrt(6), rel_tol=1e-9)
        # --- the two locked-joint formulas: published 0.011765 (6.20), physical 0.004345 (docs/theory.md §3)
        assert round(f3.dynamic_locked_published, 6) == 0.011765
        assert round(f3.dynamic_locked, 6) == 0.004345
        assert math.isclose(f3.dynamic_locked_published, (s3 / 2) * (10 / 3) / np.linalg.det(H622), rel_tol=1e-9)
        assert math.isclose(f3.dynamic_locked, (s3 / 2) / np.linalg.det(H622[:2, :2]), rel_tol=1e-9)
        # --- simulation (a): aba on the reduced model gives the physical index, not the published one
        assert math.isclose(d_aba, f3.dynamic_locked, rel_tol=1e-9)
        assert abs(d_aba - f3.dynamic_locked_published) > 1e-3
        assert np.allclose(qdd_free[:2], Hinv[:2, :2], atol=1e-9) and np.abs(qdd_free[2]).max() > 1e-3
        # --- simulation (b): a stiffer brake converges to the reduced model's acceleration
        err = {K: np.linalg.norm(a - acc_true) / np.linalg.norm(acc_true) for K, a in brakes.items()}
        assert err[1e6] < 0.02 and err[1e6] < err[1e4] < err[1e2]
        assert np.linalg.norm(brakes[1e6] - M_pub @ tau_A) > 10 * np.linalg.norm(brakes[1e6] - acc_true)
        # --- maps against the dissertation's closed forms (6.19), (6.20) and the physical closed form
        c2, c3, c23 = np.cos(T2), np.cos(T3), np.cos(T2 + T3)
        X = 112 / 9 - 9 * c2**2 - 7 * c3**2 - 4 * c23**2 + 9 * c2 * c3 * c23
        assert np.allclose(d_free, np.abs(np.sin(T2)) / (50 * X), atol=1e-9)
        assert np.allclose(d_pub, np.abs(np.sin(T2) + np.sin(T2 + T3)) / (25 * X), atol=1e-9)
        Hcf = H_closed_form(T2, T3)
        detHAA = Hcf[0, 0] * Hcf[1, 1] - Hcf[0, 1] ** 2
        assert np.allclose(d_phys, np.abs(np.sin(T2) + np.sin(T2 + T3)) / detHAA, atol=1e-9)
        assert np.nanmin(ratio) >= 1.0 - 1e-9
        print("notebook 2: all checks passed")
        """
    ),
]


# ---------------------------------------------------------------------------- 03
NB03: list[Cell] = [
    md(
        """
        # 3 · Any URDF: which joints are critical, where, and how often

        Notebooks 1 and 2 used a textbook arm. Here the same questions are asked of real arms
        shipped by `example-robot-data`: the 7-joint Franka **Panda** and the 6-joint **UR5**.
        You will learn to

        1. load an arm from a URDF and check that the Jacobian ftpin uses is the right one;
        2. read a fault-tolerance report: which locked or free-swinging joint is fatal at a
           posture, and *why* (the null space, again);
        3. see that fault tolerance depends on the **task** (a UR5 is not redundant for the full
           pose, but has r = 3 for positioning);
        4. collect **statistics over the joint range**: how often is each joint the worst to lose,
           how far the arm is from the optimum (4.37);
        5. look at the worst failure in a **MeshCat** view embedded in the page.

        Reading time about 15 minutes. Every index is the one of notebooks 1 and 2: ρ_S (4.4),
        (4.34); the worst case and its bound (4.37); the physical locked-joint index
        w(J_A (H_AA)⁻¹) (docs/theory.md §3) and the free-swinging index (4.19).
        """
    ),
    code(
        """
        import math
        import warnings

        import matplotlib.pyplot as plt
        import numpy as np

        import ftpin
        from ftpin import indices as ix
        from ftpin.analysis.maps import configuration_map
        from ftpin.viz import FailureScene

        %matplotlib inline
        np.set_printoptions(precision=4, suppress=True)
        print("example-robot-data arms known to ftpin:", ", ".join(ftpin.EXAMPLE_ROBOTS))
        """
    ),
    md(
        """
        ## 3.1 The Panda and its Jacobian

        `Arm.from_example("panda")` reads the URDF and SRDF of example-robot-data. The arm is the
        chain from the root to the tool frame (the SRDF end effector, `panda_hand_tcp`); the two
        finger joints are held at their reference values, so n = 7. The reference posture is
        the SRDF's `default` group state. For any URDF file use
        `ftpin.Arm.from_urdf(path, tip="my_tool_frame")`.

        The spatial Jacobian has rows (vx, vy, vz, wx, wy, wz) in world axes with the tool point
        as origin (Pinocchio `LOCAL_WORLD_ALIGNED`, docs/theory.md §1). Never trust a Jacobian you have not
        checked: its linear rows must be the derivative of the tool position, which central
        differences of Pinocchio's forward kinematics give independently.
        """
    ),
    code(
        """
        panda = ftpin.Arm.from_example("panda")
        print(panda, "| tool:", panda.tip, "| reference:", panda.reference_source)
        print("joints:", panda.joint_names)
        q0 = np.array(panda.q_ref)
        J0 = panda.jacobian(q0, "spatial")

        h = 1e-6
        fd = np.column_stack([
            (panda.tip_placement(q0 + h * e).translation - panda.tip_placement(q0 - h * e).translation) / (2 * h)
            for e in np.eye(panda.n)
        ])
        print("max |J_linear - finite differences| =", np.abs(J0[:3] - fd).max())
        """
    ),
    md(
        """
        ## 3.2 Reading the report

        `ftpin.analyze(arm, q, task=..., failures=f)` evaluates every locked set of size 1..f and
        every free-swinging set of size 1..f. A 7-joint arm doing a 6-dimensional task has
        r = 1: any *two* locked joints leave 5 columns for 6 task directions, so every ρ_S with
        |S| = 2 is 0 (f > r). The interesting column is f = 1.
        """
    ),
    code(
        """
        rep = ftpin.analyze(panda, q0, task="spatial", failures=2)
        print(rep)
        nhat = ix.null_space(J0)[:, 0]
        print("unit null vector n^ =", nhat, "  -> rho_i = |n^_i| (4.30)")
        """
    ),
    md(
        """
        At the reference posture joints 2, 4 and 6 are **fault-intolerant** when locked: the
        unit null vector (the direction of self-motion) has zero components there. With joints
        1, 3 and 5 at zero the arm lies in a vertical plane; the odd joints' axes lie in that
        plane and the even joints' axes are perpendicular to it, and the only self-motion turns
        joints 1, 3, 5, 7. So none of joints 2, 4, 6 takes part in it, and losing any of them
        loses a task direction. A rank test of the reduced Jacobian (a different algorithm,
        SVD) agrees.

        The dynamic columns tell a second story: with **joint 7 free-swinging**, d = 0. A
        passive joint transmits every force and moment except the moment about its own axis,
        so the last body's inertial moment about that axis must vanish: a linear constraint on
        the last body's acceleration that no torque of the other joints can lift. One task
        direction of acceleration is lost, at every posture. A free joint 6 is nearly as bad.
        `report.failure(...)` picks one scenario:
        """
    ),
    code(
        """
        for i in range(panda.n):
            print(f"{panda.joint_names[i]:13s} rank(J without column) = {np.linalg.matrix_rank(np.delete(J0, i, 1), tol=1e-9)}"
                  f"   rho = {rep.failure(locked=[panda.joint_names[i]]).relative_manipulability:.4f}")
        print(rep.failure(free=["panda_joint7"]))
        """
    ),
    md(
        """
        The locked-arm model is a second, independent route to the same numbers: `arm.locked`
        builds the arm with the joint removed by `pinocchio.buildReducedModel`, whose
        Jacobian and inertia are computed by Pinocchio from scratch. Its Jacobian is J with one
        column removed, and its CRBA inertia is H_AA, the matrix of the physical locked-joint
        index w(J_A (H_AA)⁻¹) (docs/theory.md §3).
        """
    ),
    code(
        """
        H0 = panda.inertia(q0)
        lock = panda.locked(["panda_joint5"], q0)
        J_red, H_red = lock.jacobian(lock.q_ref, "spatial"), lock.inertia(lock.q_ref)
        keep = [i for i in range(7) if i != 4]
        print("reduced Jacobian == J without column 5:", np.allclose(J_red, J0[:, keep], atol=1e-12))
        print("reduced CRBA == H_AA:", np.allclose(H_red, H0[np.ix_(keep, keep)], atol=1e-9))
        d_red = ix.dynamic_manipulability(J_red, H_red)
        print("w(J_A H_red^-1) =", d_red, " report:", rep.failure(locked=["panda_joint5"]).dynamic_locked)
        """
    ),
    md(
        """
        ## 3.3 Over the joint range: statistics

        One posture proves little; a designer wants to know how the arm behaves over its
        whole joint range. We draw 20 000 configurations uniformly within the joint limits and
        hand the whole batch to the same `ftpin.analyze`: it fills the Jacobians and inertias
        from Pinocchio in one loop and computes every index batched, returning a report whose
        fields have a leading axis of length N. `batch.statistics()` summarises it (the CLI's
        `ftpin analyze panda --samples 20000` prints the same table).
        """
    ),
    code(
        """
        Q = panda.sample(20_000, seed=0)
        batch = ftpin.analyze(panda, Q, task="spatial", failures=1)
        print(batch.statistics().to_text())
        wc = batch.worst_case[1]
        rho = wc.all_values                                   # (20000, 7): rho_i per sample
        ok = ~np.isnan(wc.relative_manipulability)
        d_free = np.stack([batch.failure(free=[j]).dynamic_free for j in panda.joint_names], axis=-1)
        d_lock = np.stack([batch.failure(locked=[j]).dynamic_locked for j in panda.joint_names], axis=-1)
        worst_counts = np.bincount(wc.joint_indices[ok, 0], minlength=7)
        print("worst joint to lose, share of samples:", np.round(worst_counts / ok.sum(), 3))
        """
    ),
    code(
        """
        labels = [f"j{i + 1}" for i in range(7)]
        fig, axes = plt.subplots(1, 3, figsize=(16, 4.2))
        axes[0].boxplot([rho[ok, i] for i in range(7)], showfliers=False)
        axes[0].set_xticks(range(1, 8), labels)
        axes[0].axhline(wc.bound, color="tab:red", ls="--", label="optimum 1/sqrt(7) (4.37)")
        axes[0].set_title("rho_i when joint i locks, over the joint range", fontsize=10)
        axes[0].legend(fontsize=8)
        axes[1].bar(labels, worst_counts / ok.sum(), color="tab:orange")
        axes[1].set_title("how often joint i is the worst one to lose", fontsize=10)
        axes[2].hist(wc.relative_manipulability[ok], bins=60, color="tab:blue")
        axes[2].axvline(wc.bound, color="tab:red", ls="--")
        axes[2].set_yscale("log")
        axes[2].set_title("worst single-failure rho over the samples", fontsize=10)
        plt.tight_layout()
        plt.show()

        fig, ax = plt.subplots(figsize=(8, 3.8))
        pos = np.arange(7)
        ax.bar(pos - 0.2, np.median(d_lock, 0), 0.4, label="locked (physical)")
        ax.bar(pos + 0.2, np.median(d_free, 0) + 1e-3, 0.4, label="free-swinging")
        ax.set_yscale("log")
        ax.set_xticks(pos, labels)
        ax.set_ylabel("median dynamic index")
        ax.legend()
        ax.set_title("Panda: locked vs free-swinging single failures (median over the samples)", fontsize=10)
        plt.show()
        """
    ),
    md(
        """
        The Panda is far from optimally fault tolerant: the median of its worst single-failure
        ρ is a few percent of the bound 1/√7 ≈ 0.378, and joint 4 (the elbow) is the worst one
        to lose in most of the workspace. The geometry says why: the axes of joints 1–3 nearly
        meet at the shoulder and those of 5–7 nearly at the wrist, so the elbow is almost the
        only joint that changes the shoulder–wrist distance; the small link offsets of the
        Panda are all that keep ρ₄ above zero. A free-swinging failure is much worse than a locked
        one for the wrist joints, and a free joint 7 is always fatal.

        ## 3.4 A map over two joints

        The dissertation's Figures 6.3/6.4 are maps over two joints with the others fixed; the same
        view of the Panda, over joints 4 and 6. Not at the reference posture: there joints 3 and
        5 are at zero, which keeps joint 2 fault-intolerant whatever joints 4 and 6 do (try it:
        the map is identically 0). We fix the other joints at a *typical* sampled posture, the
        one whose worst case is the median of the samples (the white star).
        """
    ),
    code(
        """
        k_view = int(np.argsort(wc.relative_manipulability)[len(Q) // 2])
        q_view = Q[k_view]                                    # a typical posture: median worst case
        pmaps = {idx: configuration_map(panda, idx, ["panda_joint4", "panda_joint6"], grid=81, q=q_view,
                                        task="spatial", progress=False)
                 for idx in ["min_relative"] + [f"relative:{j}" for j in panda.joint_names]}
        g4, g6 = pmaps["min_relative"].x, pmaps["min_relative"].y
        Z = pmaps["min_relative"].values
        rho_grid = np.stack([pmaps[f"relative:{j}"].values for j in panda.joint_names])
        worst_grid = np.argmin(rho_grid, axis=0)

        fig, axes = plt.subplots(1, 2, figsize=(13, 4.5))
        cs = axes[0].contourf(np.degrees(g4), np.degrees(g6), Z, levels=20, cmap="viridis")
        fig.colorbar(cs, ax=axes[0], label="min_i rho_i")
        cs = axes[1].contourf(np.degrees(g4), np.degrees(g6), worst_grid + 1, levels=np.arange(0.5, 8.5), cmap="tab10")
        fig.colorbar(cs, ax=axes[1], ticks=range(1, 8), label="worst joint")
        for ax in axes:
            ax.plot(np.degrees(q_view[3]), np.degrees(q_view[5]), "w*", ms=14)
            ax.set_xlabel("panda_joint4 [deg]")
            ax.set_ylabel("panda_joint6 [deg]")
        axes[0].set_title("Panda: worst single-failure rho (others at q_view)", fontsize=10)
        axes[1].set_title("which locked joint is the worst", fontsize=10)
        plt.show()
        """
    ),
    md(
        """
        ## 3.5 The task decides: a UR5 positioning a point

        A 6-joint UR5 has r = 0 for the full pose: every locked joint is fatal. Asked only to
        *position* its tool point (task `position`, m = 3), it has r = 3 and can survive up to
        three locked joints. Two things to notice in its report:

        * `wrist_3_joint` has ρ = 1: the tool frame `tool0` lies on its axis, so that joint
          never moved the task point; losing it costs nothing;
        * the identity (4.36) fixes the sum Σ_{|S| = 2} ρ_S² = C(3, 2) = 3, and the bound for
          two failures is √(C(3, 2)/C(6, 2)) = 1/√5 ≈ 0.447 (compare notebook 4, where an arm
          reaching it at its design posture is built).
        """
    ),
    code(
        """
        ur5 = ftpin.Arm.from_example("ur5")
        rep5 = ftpin.analyze(ur5, task="position", failures=3)
        print(rep5)
        batch5 = ftpin.analyze(ur5, ur5.sample(20_000, seed=1), task="position", failures=3, dynamics=False)
        wc5 = batch5.worst_case
        fig, ax = plt.subplots(figsize=(8, 3.8))
        for f, w in wc5.items():
            v = w.relative_manipulability[~np.isnan(w.relative_manipulability)]
            ax.hist(v, bins=60, histtype="step", lw=2, label=f"f = {f}: bound {w.bound:.3f}")
        ax.set_yscale("log")
        ax.set_xlabel("worst-case rho over the samples")
        ax.legend()
        ax.set_title("UR5, position task: worst f-joint locked failure", fontsize=10)
        plt.show()
        """
    ),
    md(
        """
        ## 3.6 Look at it: the worst failure in MeshCat

        `ftpin.viz.FailureScene` draws the arm at q from its URDF meshes, marks locked joints
        (red, with a padlock) and free-swinging ones (amber), overlays the manipulability
        ellipsoid at the tool before (blue) and after (purple) the failure, and, when some
        redundancy is left after the failure, animates the self-motion still possible with the
        tool held still (the Panda has none left: r − f = 0). `worst_failure` picks the set with
        the smallest ρ; we show it at the typical posture `q_view` of §3.4. The view is a
        self-contained static HTML page (no server needed: drag to rotate, scroll to zoom);
        `scene.save_html("panda.html")` writes the same page to a file, and `scene.show()`
        outside Jupyter serves it live on 127.0.0.1.
        """
    ),
    code(
        """
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")                   # DAE meshes cannot be recoloured
            scene = FailureScene.worst_failure(panda, q_view, 1, task="spatial")
        print(scene.summary.to_text())
        html = scene.to_html()
        scene.show(mode="inline")
        """
    ),
    md(
        """
        ## Summary

        * A report per posture says which locked or free joint is fatal; the null space says
          why. At the Panda's reference posture joints 2, 4, 6 cannot be lost; a free joint 7 is
          fatal everywhere.
        * The reduced Pinocchio model (`arm.locked`) reproduces the reduced Jacobian and H_AA.
        * Statistics over the joint range show how far an arm is from the optimum of (4.37);
          the Panda's median worst case is a few percent of it.
        * The task matters: a UR5 is redundant (r = 3) for positioning.

        ### Checks
        """
    ),
    code(
        """
        # --- the Jacobian is the derivative of the tool position (finite differences)
        assert np.abs(J0[:3] - fd).max() < 1e-6
        # --- reference posture: joints 2, 4, 6 fault-intolerant, confirmed by an SVD rank test
        intolerant = [j for j in panda.joint_names if rep.failure(locked=[j]).fault_intolerant]
        assert intolerant == ["panda_joint2", "panda_joint4", "panda_joint6"]
        ranks = [np.linalg.matrix_rank(np.delete(J0, i, 1), tol=1e-9) for i in range(7)]
        assert ranks == [6, 5, 6, 5, 6, 5, 6]
        # --- rho = w(J_S) / w(J) by determinants (4.4), from fresh Pinocchio Jacobians, agrees with the batch
        k = np.arange(0, len(Q), 997)
        Jk = panda.jacobian(Q[k], "spatial")
        assert np.allclose(Jk, batch.jacobian[k], atol=1e-12)
        wJ = np.sqrt(np.linalg.det(Jk @ np.swapaxes(Jk, -1, -2)))
        for i in range(7):
            Ji = np.delete(Jk, i, axis=2)
            assert np.allclose(np.sqrt(np.abs(np.linalg.det(Ji @ np.swapaxes(Ji, -1, -2)))) / wJ, rho[k, i], atol=1e-6)
        # --- identity (4.36) and bound (4.37) on every sample
        assert np.allclose(np.sum(rho[ok] ** 2, axis=-1), 1.0, atol=1e-9)
        assert math.isclose(wc.bound, 1 / math.sqrt(7))
        assert np.all(wc.relative_manipulability[ok] <= wc.bound + 1e-12)
        # --- the map: min over the per-joint maps; a 3 x 3 map centred on q_view agrees with the batch there
        assert np.allclose(rho_grid.min(axis=0), Z, atol=1e-12)
        tiny = configuration_map(panda, "min_relative", ["panda_joint4", "panda_joint6"], grid=3, q=q_view,
                                 x_range=(q_view[3] - 0.1, q_view[3] + 0.1), y_range=(q_view[5] - 0.1, q_view[5] + 0.1),
                                 task="spatial", progress=False)
        assert math.isclose(tiny.values[1, 1], wc.relative_manipulability[k_view], rel_tol=1e-9, abs_tol=1e-12)
        assert np.all(rep.worst_case[2].relative_manipulability == 0.0) and rep.worst_case[2].bound == 0.0
        # --- reduced Pinocchio model == J without the column, and H_AA; the physical locked index
        assert np.allclose(J_red, J0[:, keep], atol=1e-12) and np.allclose(H_red, H0[np.ix_(keep, keep)], atol=1e-9)
        assert math.isclose(d_red, rep.failure(locked=["panda_joint5"]).dynamic_locked, rel_tol=1e-9)
        # --- a free last joint is fatal for the spatial task at every sample
        assert np.all(d_free[:, 6] == 0.0) and np.all(d_lock[ok, 6] > 0.0)
        # --- UR5, position task: rho = 1 for the joint whose axis holds the tool point; (4.36), (4.37)
        assert math.isclose(rep5.failure(locked=["wrist_3_joint"]).relative_manipulability, 1.0, rel_tol=1e-9)
        ok5 = ~batch5.singular
        for f in (1, 2, 3):                                         # (4.36): sum = C(3, f)
            assert np.allclose(np.sum(wc5[f].all_values[ok5] ** 2, -1), math.comb(3, f), atol=1e-8)
            assert np.all(wc5[f].relative_manipulability[ok5] <= wc5[f].bound + 1e-12)
        assert math.isclose(wc5[2].bound, 1 / math.sqrt(5)) and math.isclose(wc5[3].bound, math.sqrt(1 / 20))
        # --- the view: self-contained HTML of the worst failure at q_view
        worst_name = panda.joint_names[int(wc.joint_indices[k_view, 0])]
        assert scene.locked == (worst_name,)
        assert "<script src=" not in html and len(html) > 10_000
        print("notebook 3: all checks passed")
        """
    ),
]


# ---------------------------------------------------------------------------- 04
NB04: list[Cell] = [
    md(
        """
        # 4 · Equally fault-tolerant arms (dissertation chapter 5)

        Notebook 1 ended with a design target: the worst-case relative manipulability can never
        exceed √(C(r, f)/C(n, f)) (4.37), and an arm reaches it exactly when **every** ρ_S with
        |S| = f is equal (5.1). The dissertation calls such an arm *equally fault tolerant* to f
        failures. This notebook teaches

        1. why equal fault tolerance to two failures is rare: the structure of the null-space
           projector (5.2)–(5.5), the dissertation's integer test (5.6)–(5.7), and what it misses;
        2. the existence table for task dimensions m = 2 … 6;
        3. the dissertation's 6-joint designs for 3-dimensional tasks, (5.8)–(5.11), with DH tables, and
           why a planar arm with orientation cannot be one;
        4. a design the dissertation missed: a **10-joint arm for a 5-dimensional task** in which any two
           joints may fail;
        5. the whole pipeline: design Jacobian → DH table → URDF → Pinocchio, where the numbers
           are measured again, with MeshCat views.

        Reading time about 20 minutes.
        """
    ),
    code(
        """
        import math
        import tempfile
        import warnings
        from itertools import combinations, product
        from pathlib import Path

        import matplotlib.pyplot as plt
        import numpy as np

        import ftpin
        from ftpin import indices as ix
        from ftpin.design import (
            equal_ft_design,
            equal_ft_existence,
            equal_ft_summary,
            existence_table,
            synthesize,
        )
        from ftpin.design.constructions import paley_conference_matrix
        from ftpin.viz import FailureScene

        %matplotlib inline
        np.set_printoptions(precision=4, suppress=True)
        workdir = Path(tempfile.mkdtemp(prefix="ftpin_nb04_"))   # emitted URDFs go here
        """
    ),
    md(
        """
        ## 4.1 What equal fault tolerance forces on the null space

        Recall ρ_S² = det P_N[S, S] with P_N = N Nᵀ (4.34). Equal fault tolerance to one failure
        fixes the diagonal: pᵢᵢ = ρᵢ² = r/n. By the dissertation's Theorem 4, equal fault tolerance to
        f ≥ 2 failures implies it for 1, …, f, so every 2 × 2 principal minor is also fixed
        (5.2): (r/n)² − pᵢⱼ² = r(r − 1)/(n(n − 1)). Hence every off-diagonal entry has the same
        magnitude, and after flipping signs of columns of J (which changes nothing) (5.3)

        P_N = a I + b S,  a = r/n,  b = −(1/n) √(r(n − r)/(n − 1)),

        with S a symmetric matrix of ±1 off the diagonal and 0 on it (a *Seidel matrix*).
        P_N is a projector, P_N² = P_N; reading off an off-diagonal entry gives (5.4)
        b = 2ab + q b², i.e. (5.5) q = (1 − 2a)/b must be the integer n₁ − n₂ − 1 counting the
        signs in a column of S. With n = m + r this is (5.6)

        q = (r − m) √((r + m − 1)/(m r)),

        and since m q² = r² − (m + 1) r − m(m − 2) + m²(m − 1)/r, **r must divide m²(m − 1)** (5.7).
        A handful of redundancies survive, computed here from (5.6)–(5.7) directly. (For m = 2,
        r = 4 the dissertation prints q = √5/2; (5.5) and (5.6) both give √10/2 ≈ 1.58. Either way it is
        not an integer, so the conclusion stands.)
        """
    ),
    code(
        """
        def integer_test_5_7(m):
            # (5.7): r | m^2 (m - 1); (5.6): q integer; r = 1 cannot tolerate two failures
            cands = [r for r in range(1, m * m * (m - 1) + 1) if (m * m * (m - 1)) % r == 0]
            q = {r: (r - m) * math.sqrt((r + m - 1) / (m * r)) for r in cands}
            return cands, [r for r in cands if abs(q[r] - round(q[r])) < 1e-9], q


        for m in range(2, 7):
            cands, ints, q = integer_test_5_7(m)
            print(f"m = {m}: r | {m * m * (m - 1):3d} -> r in {cands};  integer q for r in {ints} "
                  f"(q = {[round(q[r], 3) for r in ints]})")
        """
    ),
    md(
        """
        The integer test is **necessary, not sufficient**. P_N = aI + bS is a projector exactly when
        S has only two eigenvalues; the columns of J, after orthonormalising its rows, then form
        an *equiangular tight frame* of n lines in ℝᵐ. Two classical facts decide most cases
        (ftpin's `existence` module states the full reasoning for every (m, n, f)):

        * if n = 2m (r = m, q = 0), S² = (n − 1)I: S is a **symmetric conference matrix**, which
          exists only if n ≡ 2 (mod 4) and n − 1 is a sum of two squares (Belevitch);
          n = 4 (m = 2) and n = 8 (m = 4) fail, **n = 6 (m = 3) and n = 10 (m = 5) work**
          (Paley's construction from the finite fields GF(5) and GF(9));
        * otherwise the two eigenvalues of S must be odd integers (Lemmens–Seidel), and there are
          at most m(m + 1)/2 equiangular lines in ℝᵐ (Gerzon).

        The dissertation combined the integer test with attempts to construct N, and concluded that no
        design exists for m = 4, 5 or 6. For m = 4 that is right; for m = 5 it is wrong (n = 10
        exists, §4.4 below) and for m = 6 an abstract 6 × 16 Jacobian exists (the Clebsch graph), whose
        realisation as a revolute chain is an open question. The smallest case can be settled
        by brute force: no Seidel matrix of order 4 squares to 3I, so no 2 × 4 Jacobian is
        equally fault tolerant to two failures (the dissertation's m = 2 result).
        """
    ),
    code(
        """
        pairs = list(combinations(range(4), 2))
        squares = 0
        for signs in product((-1, 1), repeat=len(pairs)):       # all 64 Seidel matrices of order 4
            S = np.zeros((4, 4))
            for (i, j), s in zip(pairs, signs, strict=True):
                S[i, j] = S[j, i] = s
            squares += np.allclose(S @ S, 3 * np.eye(4))
        print("Seidel matrices of order 4 with S^2 = 3 I:", squares)

        table = existence_table(ms=range(2, 7), n_max=20, fs=(2,))
        status = {(e.m, e.n): e.status for e in table}
        for m in range(2, 7):
            found = [n for n in range(m + 2, 21) if status.get((m, n)) == "exists"]
            opened = [n for n in range(m + 2, 21) if status.get((m, n)) == "open"]
            print(f"m = {m}: equally fault tolerant to 2 failures for n in {found or 'none'}"
                  + (f", open: {opened}" if opened else ""))
        print()
        print(equal_ft_existence(5, 10, 2))
        """
    ),
    code(
        """
        code_of = {"none": 0, "open": 1, "exists": 2}
        grid = np.full((5, 19), np.nan)
        for (m, n), st in status.items():
            if 2 <= n <= 20:
                grid[m - 2, n - 2] = code_of[st]
        fig, ax = plt.subplots(figsize=(11, 3.2))
        ax.imshow(grid, cmap=plt.matplotlib.colors.ListedColormap(["#dddddd", "#f6c85f", "#2a9d8f"]),
                  vmin=-0.5, vmax=2.5, aspect="auto", extent=(1.5, 20.5, 6.5, 1.5))
        for (m, n), st in status.items():
            if st == "exists":
                ax.text(n, m, "✓", ha="center", va="center", color="w", fontsize=12)
        ax.set_xlabel("joints n")
        ax.set_ylabel("task dimension m")
        ax.set_xticks(range(2, 21))
        ax.set_title("An m x n Jacobian equally fault tolerant to two failures: exists (green), open (amber), none (grey)",
                     fontsize=10)
        plt.show()
        """
    ),
    md(
        """
        ## 4.2 The dissertation's design for 3-dimensional tasks: (5.8)

        For m = 3, r = 3 (n = 6), a = 1/2 and |b| = 1/(2√5): the six rows of N have norm
        ρᵢ = 1/√2 and make angles with cos = |b|/a = 1/√5 with each other. Geometrically
        (Figure 5.2) they are the north pole and a regular pentagon at latitude
        90° − arccos(1/√5) on a sphere of radius 1/√2: the six **diagonals of an icosahedron**,
        the largest set of equiangular lines in ℝ³. Every single failure leaves ρᵢ = 1/√2 and
        every double failure ρᵢⱼ = √(a² − b²) = 1/√5, the bound √(C(3,2)/C(6,2)) = √(3/15).
        The dissertation's (5.8), written out:
        """
    ),
    code(
        """
        r5 = math.sqrt(5.0)
        c1, c2 = math.sqrt((5 + r5) / 20), math.sqrt((5 - r5) / 20)
        u, v, t = (r5 - 1) / (2 * math.sqrt(10)), (r5 + 1) / (2 * math.sqrt(10)), 1 / math.sqrt(10)
        N58 = np.array([[0, 0, 1 / math.sqrt(2)], [0, math.sqrt(2 / 5), t], [-c1, u, t],
                        [-c2, -v, t], [c2, -v, t], [c1, u, t]])
        print("N^T N = I:", np.allclose(N58.T @ N58, np.eye(3)))
        P = N58 @ N58.T
        print("P_N (5.3):\\n", P)
        rho1 = np.sqrt(np.diag(P))
        rho2 = np.array([math.sqrt(np.linalg.det(P[np.ix_(S, S)])) for S in combinations(range(6), 2)])
        print("rho_i  =", rho1, " 1/sqrt2 =", 1 / math.sqrt(2))
        print("rho_ij in [", rho2.min(), ",", rho2.max(), "]  1/sqrt5 =", 1 / r5)

        fig = plt.figure(figsize=(5, 5))
        ax = fig.add_subplot(projection="3d")
        uu, vv = np.meshgrid(np.linspace(0, 2 * np.pi, 40), np.linspace(0, np.pi, 20))
        R = 1 / math.sqrt(2)
        ax.plot_wireframe(R * np.cos(uu) * np.sin(vv), R * np.sin(uu) * np.sin(vv), R * np.cos(vv), lw=0.3, color="0.7")
        ax.scatter(*N58.T, s=60, color="tab:red")
        for k, p in enumerate(N58):
            ax.text(*(1.12 * p), str(k + 1))
            ax.plot(*np.array([-p, p]).T, color="tab:red", lw=0.8)
        ax.set_box_aspect((1, 1, 1))
        ax.set_title("Rows of N (5.8): Figure 5.2", fontsize=10)
        plt.show()
        """
    ),
    md(
        """
        Any J with this null space has the same fault tolerance, e.g. (5.9); permuting rows of N
        or negating them gives the rest of the family. To be an *arm*, each column of the full
        6 × n spatial Jacobian must be the Plücker line of a joint axis, (mᵢ; zᵢ) with unit zᵢ and
        mᵢ ⊥ zᵢ (docs/theory.md §5). A positional design fixes the moments and leaves the axes to be
        completed (5.10); an orientational one fixes the unit axes (5.11). From consecutive
        lines the DH parameters follow (common normals). ftpin's `synthesize` does that; on the
        dissertation's own (5.10), rounded to 4 decimals and therefore projected onto the nearest valid
        lines (by < 10⁻⁴), it reproduces the |α| and a columns of **Table 5.1**:
        """
    ),
    code(
        """
        J510 = np.array([
            [1, -0.4472, -0.4472, -0.4472, -0.4472, -0.4472],
            [0, 0.0788, 0.4600, -0.8231, 0.8717, -0.5873],
            [0, -0.8910, 0.7671, -0.3502, -0.2005, 0.6746],
            [0, 0.1735, 0.7171, 0.8787, 0.8898, 0.7956],
            [0, 0.9848, 0.6970, -0.4774, 0.4564, -0.6058],
            [1, 0, 0, 0, 0, 0]])
        table51 = {"alpha": [90, -35.8, 72.7, 55.7, 64.4, 0],          # the dissertation's Table 5.1
                   "a": [0.7175, 0.1875, 1.5783, 1.9165, 1.7179, 1.0000]}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")                            # "projected onto lines"
            syn510 = synthesize(J510, kind="spatial")
        print(syn510.table)
        print("largest projection of a rounded column onto a line:", syn510.max_projection)
        print("|alpha| ftpin:", np.round(np.abs(np.degrees(syn510.table.alpha)), 2), " dissertation:", np.abs(table51["alpha"]))
        print("a      ftpin:", np.round(syn510.table.a, 4), " dissertation:", table51["a"])
        print("rho_ij of the positional rows of (5.10):", np.unique(np.round(ix.relative_manipulabilities(J510[:3], 2), 4)))
        """
    ),
    md(
        """
        **A planar arm with orientation cannot do this** (the argument after (5.9)): for a planar
        nR arm with task (x, y, yaw) the yaw row of J is all ones. Choose the equal-fault-tolerant
        null space in the form (5.8) up to signs and order: its last column has one entry
        ±1/√2 and five entries ±1/√10. The row of ones times that column would have to vanish:
        ±1/√2 + k/√10 = 0 for an integer k, i.e. k = ±√5, irrational. So no planar arm is
        equally fault tolerant to two failures if orientation is part of its task.

        ## 4.3 ftpin's designs, emitted and measured in Pinocchio

        `ftpin.design.equal_ft_design(3, kind="position")` builds the positional arm from the same
        null space, synthesises its DH table, and `design.write` emits a URDF (with an SRDF whose
        group state `nominal` is the design configuration). Loading that file back with
        `ftpin.Arm.from_urdf` and computing Pinocchio's Jacobian closes the loop: the numbers
        below are measured on the URDF, not on the design matrix.
        """
    ),
    code(
        """
        def emit_and_measure(design, filename):
            urdf, _srdf = design.write(workdir / filename)
            arm = ftpin.Arm.from_urdf(urdf)                 # picks up <stem>.srdf: q_ref = nominal
            J = arm.jacobian(arm.q_ref, task=design.task)
            return arm, J


        designs, arms, jacs = {}, {}, {}
        for kind in ("position", "orientation"):
            designs[kind] = equal_ft_design(3, kind=kind)
            arms[kind], jacs[kind] = emit_and_measure(designs[kind], f"equal_ft_3x6_{kind}.urdf")
            rho_1 = ix.relative_manipulabilities(jacs[kind], 1)
            rho_2 = ix.relative_manipulabilities(jacs[kind], 2)
            print(f"{kind:11s}: URDF in Pinocchio at q_nominal ({arms[kind].reference_source}): "
                  f"rho_i in [{rho_1.min():.6f}, {rho_1.max():.6f}], rho_ij in [{rho_2.min():.6f}, {rho_2.max():.6f}]")
        print()
        print(designs["position"].table)
        """
    ),
    md(
        """
        The positional arm with joints 2 and 5 locked. Red rings and padlocks mark the locked
        joints; the blue ellipsoid is the tool's velocity ellipsoid before the failure, the
        purple one after; the animation is the self-motion still available with the tool held
        still: r − f = 1 degree of redundancy is left.
        """
    ),
    code(
        """
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            scene3 = FailureScene(arms["position"], arms["position"].q_ref, locked=["joint2", "joint5"], task="position")
        print(scene3.summary.to_text())
        scene3.show(mode="inline")
        """
    ),
    md(
        """
        ## 4.4 New: a 10-joint arm for 5-dimensional tasks

        For m = 5 the dissertation's test leaves r = 5 (n = 10, q = 0), which it rejected. But a
        symmetric conference matrix of order 10 exists: Paley's, from the field GF(9). With it
        P_N = I/2 + S/6 (a = 1/2, b = ±1/6) is a rank-5 projector, and every two-failure index is

        ρᵢⱼ = √(a² − b²) = √(1/4 − 1/36) = √2/3 = √(C(5, 2)/C(10, 2)) = √(10/45) ≈ 0.4714,

        the bound (4.37): **any two of the ten joints may fail** and the arm keeps the same,
        optimal dexterity. We check the matrix's defining properties independently, then realise
        it for the task (vx, vy, vz, wx, wy) (a tool that is positioned and tilted but free to
        spin about the world z axis, like a drill or a nozzle pointing along z), emit it and
        measure it in Pinocchio.
        """
    ),
    code(
        """
        S10 = paley_conference_matrix(9).astype(float)
        print("S symmetric, zero diagonal, +-1 elsewhere:", np.allclose(S10, S10.T), np.all(np.diag(S10) == 0),
              np.all(np.abs(S10[~np.eye(10, dtype=bool)]) == 1))
        print("S^2 = 9 I:", np.allclose(S10 @ S10, 9 * np.eye(10)))
        for sign in (+1, -1):
            P10 = np.eye(10) / 2 + sign * S10 / 6
            print(f"P = I/2 {'+' if sign > 0 else '-'} S/6: idempotent {np.allclose(P10 @ P10, P10)}, rank {np.linalg.matrix_rank(P10)}")

        d10 = equal_ft_design(5)
        print(d10.text().split("\\n")[0], "|", d10.notes[0])
        arm10, J10 = emit_and_measure(d10, "equal_ft_5x10.urdf")
        rho10 = ix.relative_manipulabilities(J10, 2)
        print(f"URDF in Pinocchio, task {d10.task.name}: all {rho10.size} two-failure indices in "
              f"[{rho10.min():.8f}, {rho10.max():.8f}];  sqrt(10/45) = {math.sqrt(10 / 45):.8f}")
        print("single failures:", np.unique(np.round(ix.relative_manipulabilities(J10, 1), 8)), " 1/sqrt2 =", 1 / math.sqrt(2))
        print(d10.table)

        # the SRDF written next to the URDF records the design's task and nominal posture: the arm
        # knows both (the CLI's `ftpin analyze equal_ft_5x10.urdf` uses them by default)
        print("arm10.default_task =", arm10.default_task, "| q_ref from", arm10.reference_source)
        rep10 = ftpin.analyze(arm10, task=arm10.default_task, failures=2)
        print(f"analyze(arm10): task {rep10.task}, worst two-failure rho {rep10.worst_case[2].relative_manipulability:.6f}"
              f" (bound {rep10.worst_case[2].bound:.6f})")
        """
    ),
    code(
        """
        fig, ax = plt.subplots(figsize=(6, 5))
        M = np.full((10, 10), np.nan)
        for (i, j), val in zip(ix.failure_sets(10, 2), rho10, strict=True):
            M[i, j] = M[j, i] = val
        im = ax.imshow(M, vmin=0.40, vmax=0.50, cmap="viridis")
        fig.colorbar(im, label="rho_ij measured on the URDF")
        ax.set_xticks(range(10), range(1, 11))
        ax.set_yticks(range(10), range(1, 11))
        ax.set_title("10-joint arm: every pair of failures leaves sqrt(10/45)", fontsize=10)
        plt.show()

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            scene10 = FailureScene(arm10, arm10.q_ref, locked=["joint3", "joint8"], task=d10.task)
        print(scene10.summary.to_text())
        scene10.show(mode="inline")
        """
    ),
    md(
        """
        (The table above is about *Jacobians*; that a Jacobian is also an arm is a separate
        question, answered here by construction for (3, 6) and (5, 10).) For m = 6 the Clebsch
        graph gives an abstract 6 × 16 Jacobian with every two-failure index
        √(45/120) ≈ 0.6124; whether a chain of 16 revolute joints can realise it is open (a
        count of equations against unknowns in `ftpin.design.realization` explains why it is hard).

        ## Summary

        * Equal fault tolerance to two failures forces P_N = aI + bS with a two-eigenvalue
          Seidel matrix S: an equiangular tight frame. The dissertation's integer test (5.6)–(5.7) is a
          necessary condition only.
        * m = 3, n = 6 (the icosahedron's diagonals) and m = 5, n = 10 (Paley's conference
          matrix) exist and are realised as arms; m = 2 and m = 4 have none; no arm is equally
          fault tolerant to three or more failures.
        * ftpin's designs go through DH tables and URDF and are re-measured in Pinocchio.

        ### Checks
        """
    ),
    code(
        """
        # --- the dissertation's integer test (5.6)-(5.7), computed here, agrees with ftpin's reasoning
        for m in range(2, 7):
            cands, ints, _ = integer_test_5_7(m)
            summ = equal_ft_summary(m, 2)
            assert tuple(cands) == summ.candidates and tuple(ints) == summ.integer_candidates, m
        a24, b24 = 4 / 6, -(1 / 6) * math.sqrt(4 * 2 / 5)                 # m = 2, r = 4 in (5.3)
        assert math.isclose(integer_test_5_7(2)[2][4], (1 - 2 * a24) / b24)  # (5.6) == (5.5)
        assert math.isclose(integer_test_5_7(2)[2][4], math.sqrt(10) / 2)    # not the printed sqrt(5)/2
        assert squares == 0                                            # no conference matrix of order 4
        assert [n for n in range(4, 21) if status.get((2, n)) == "exists"] == []
        assert [n for n in range(6, 21) if status.get((4, n)) == "exists"] == []
        assert status[(3, 6)] == "exists" and status[(5, 10)] == "exists"
        # --- (5.8): rho_i = 1/sqrt 2, rho_ij = 1/sqrt 5 = sqrt(C(3,2)/C(6,2)); equiangular rows
        assert np.allclose(rho1, 1 / math.sqrt(2)) and np.allclose(rho2, 1 / r5)
        assert math.isclose(ix.worst_case_bound(6, 3, 2), 1 / r5)
        G = N58 @ N58.T / 0.5
        assert np.allclose(np.abs(G[~np.eye(6, dtype=bool)]), 1 / r5)
        # --- Table 5.1 from (5.10): |alpha| to 0.1 deg (the dissertation prints 1 decimal), a to 1e-3
        assert np.allclose(np.abs(np.degrees(syn510.table.alpha)), np.abs(table51["alpha"]), atol=0.06)
        assert np.allclose(syn510.table.a, table51["a"], atol=1e-3)
        assert syn510.max_projection < 1e-4
        # --- the emitted 3 x 6 URDFs, measured in Pinocchio: 1/sqrt 2 and 1/sqrt 5 to 1e-6
        for kind in ("position", "orientation"):
            assert np.allclose(ix.relative_manipulabilities(jacs[kind], 1), 1 / math.sqrt(2), atol=1e-6)
            assert np.allclose(ix.relative_manipulabilities(jacs[kind], 2), 1 / r5, atol=1e-6)
        # --- irrationality: 1/sqrt 2 + k/sqrt 10 = 0 has no integer solution (k = -sqrt 5)
        assert all(abs(1 / math.sqrt(2) + k / math.sqrt(10)) > 1e-3 for k in range(-10, 11))
        # --- the 10-joint design: Paley S^2 = 9 I, and all 45 two-failure indices sqrt(10/45) on the URDF
        assert np.allclose(S10 @ S10, 9 * np.eye(10))
        assert rho10.shape == (45,) and np.allclose(rho10, math.sqrt(10 / 45), atol=1e-6)
        assert math.isclose(math.sqrt(10 / 45), 0.4714, abs_tol=5e-5)
        assert d10.task.rows == ("vx", "vy", "vz", "wx", "wy")
        assert rep10.task_rows == d10.task.rows
        assert math.isclose(rep10.worst_case[2].relative_manipulability, math.sqrt(10 / 45), abs_tol=1e-6)
        # --- the views are self-contained pages naming the locked joints
        for scene, locked in ((scene3, ("joint2", "joint5")), (scene10, ("joint3", "joint8"))):
            assert scene.locked == locked and "<script src=" not in scene.to_html()
        print("notebook 4: all checks passed")
        """
    ),
]


# ---------------------------------------------------------------------------- 05
NB05: list[Cell] = [
    md(
        """
        # 5 · The optimally fault-tolerant wrist (dissertation chapter 7)

        A spherical wrist orients a tool: its joint axes all pass through one point, so the
        linear rows of its Jacobian vanish and only the 3 × n **orientational** Jacobian matters,
        whose columns are the unit joint axes. Three joints orient a tool but a single failure
        leaves two; a fourth joint gives r = 1 and the chance to survive any single failure.
        This notebook teaches

        1. why the best 4-joint wrist has every ρᵢ = 1/2, and what that means geometrically
           (the axes sum to zero) (7.1)–(7.5);
        2. the closed-form family of such wrists in two angles (α, β) (7.6)–(7.11), its
           closed-form SVD (7.12)–(7.15) and its singular members;
        3. that the best pre-failure dexterity, w = 8√3/9, is reached exactly at isotropy, and
           every isotropic wrist is optimally fault tolerant (§7.4);
        4. a common wrist that can never be equally fault tolerant, (7.17)–(7.18);
        5. the DH table, a URDF measured in Pinocchio, and a view of the wrist with each joint
           failed; and the 6-joint wrist (7.19).

        Reading time about 15 minutes.
        """
    ),
    code(
        """
        import math
        import tempfile
        import warnings
        from pathlib import Path

        import matplotlib.pyplot as plt
        import numpy as np
        from IPython.display import display

        import ftpin
        from ftpin import indices as ix
        from ftpin.design import DHTable, six_joint_wrist, wrist_dh, wrist_jacobian, wrist_svd
        from ftpin.design.wrist import isotropic_wrist_angles
        from ftpin.viz import FailureScene

        %matplotlib inline
        np.set_printoptions(precision=4, suppress=True)
        workdir = Path(tempfile.mkdtemp(prefix="ftpin_nb05_"))
        """
    ),
    md(
        """
        ## 5.1 The target: ρᵢ = 1/2

        With one degree of redundancy, ρᵢ = |n̂ᵢ| (7.1) and the unit null vector has
        Σ ρᵢ² = 1 (7.2), so min ρᵢ ≤ 1/√n = 1/2 for n = 4, with equality exactly when every
        component has magnitude 1/2. Flipping the sign of a column (reversing a joint axis) does
        not change the arm, so we may take n̂ = (1, 1, 1, 1)/2 (7.5): **an optimally fault-tolerant
        3 × 4 orientational Jacobian has four unit columns that sum to zero.**

        ## 5.2 All of them, in two angles

        Take J₁ = e_z (7.6) and J₂ at the twist α from it (7.7), J₂ = (0, −sin α, cos α). Their sum
        is 2cos(α/2) k̂ with k̂ = (0, −sin(α/2), cos(α/2)) (7.8)–(7.9). For J₃ + J₄ to cancel it,
        J₃ and J₄ must also make the angle α and have bisector −k̂: they are −J₁ and −J₂ turned by
        any angle β about k̂ (7.10). The notebook builds them that way, by the rotation, and
        compares with the closed form (7.11) that ftpin implements:
        """
    ),
    code(
        """
        def rot_about(k, angle):
            # Rodrigues: rotation by `angle` about the unit vector k
            K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
            return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


        def wrist_by_construction(alpha, beta):
            J1 = np.array([0.0, 0.0, 1.0])                                   # (7.6)
            J2 = np.array([0.0, -math.sin(alpha), math.cos(alpha)])          # (7.7)
            k = np.array([0.0, -math.sin(alpha / 2), math.cos(alpha / 2)])   # (7.9)
            R = rot_about(k, beta)                                           # (7.10)
            return np.column_stack([J1, J2, -R @ J1, -R @ J2])


        a120 = math.radians(120.0)
        J_c = wrist_by_construction(a120, a120)
        J_f = wrist_jacobian(120.0, 120.0, degrees=True)
        s3 = math.sqrt(3.0)
        J716 = np.array([[0, 0, 3 / 4, -3 / 4], [0, -s3 / 2, 3 * s3 / 8, s3 / 8], [1, -1 / 2, 1 / 8, -5 / 8]])
        print("construction:\\n", J_c)
        print("(7.11) in ftpin == construction:", np.allclose(J_f, J_c), "  == (7.16):", np.allclose(J_c, J716))
        print("column norms:", np.linalg.norm(J_c, axis=0), "  sum of columns:", J_c.sum(axis=1))
        print("rho_i:", ix.relative_manipulabilities(J_c, 1))
        """
    ),
    md(
        """
        ## 5.3 The closed-form SVD and the singular wrists

        Because of its symmetry the family has a closed-form SVD (7.12)–(7.15):
        U = R_x(α/2) R_z(β/2), Σ = diag(2 sin(α/2) sin(β/2), 2 sin(α/2) cos(β/2), 2 cos(α/2)), and
        V the 4 × 4 Hadamard-like matrix whose last column is (1, 1, 1, 1)/2. Hence

        w(J) = σ₁σ₂σ₃ = 2 sin(α/2) sin α sin β,

        and every locked joint leaves wᵢ = sin(α/2) sin α sin β = w/2. The wrist is singular
        exactly when α or β is 0 or 180° (for α = 0, J₁ = J₂; for α = 180°, J₂ = −J₁; for β = 0
        or 180°, (J₃, J₄) = (−J₁, −J₂) or (−J₂, −J₁)). At α = β = 120° the singular values are 3/2, 1, √3/2 and w = 3√3/4 (7.16).
        """
    ),
    code(
        """
        svd = wrist_svd(120.0, 120.0, degrees=True)
        print("U Sigma V1^T == J:", np.allclose(svd.U @ np.diag(svd.sigma) @ svd.V[:, :3].T, J_c))
        print("singular values: closed form", svd.singular_values, "  numpy", ix.singular_values(J_c))
        print("w =", ix.manipulability(J_c), "  2 sin(a/2) sin a sin b =", 2 * math.sin(a120 / 2) * math.sin(a120) ** 2,
              "  3 sqrt3 / 4 =", 3 * s3 / 4)

        deg = np.linspace(0.0, 180.0, 91)
        A, B = np.meshgrid(np.radians(deg), np.radians(deg), indexing="ij")
        Js = np.stack([[wrist_by_construction(a, b) for b in np.radians(deg)] for a in np.radians(deg)])
        w_map = ix.manipulability(Js)
        rho_map = ix.worst_case(Js, 1).value
        """
    ),
    md(
        """
        ## 5.4 The best wrist before any failure: isotropy

        Which member has the largest w? The columns are unit vectors, so ‖J‖²_F = σ₁² + σ₂² + σ₃² = 4
        for *every* 3 × 4 orientational Jacobian. Maximising σ₁σ₂σ₃ under that constraint
        (arithmetic–geometric mean) gives σ₁ = σ₂ = σ₃ = 2/√3: **w ≤ 8√3/9 ≈ 1.5396, with equality
        exactly at isotropy**. In the family that is tan(α/2) = √2 and β = 90°, i.e. α ≈ 109.47°.
        Conversely every isotropic 3 × 4 orientational Jacobian J = (2/√3) V₁ᵀ is optimally fault
        tolerant: its unit columns force every row of V₁ to have norm √3/2; the rows of the
        orthogonal V = [V₁ V₂] have unit norm, so |n̂ᵢ| = |V₂ᵢ| = 1/2. (7.16) has w = 1.299, 84 % of the maximum.
        """
    ),
    code(
        """
        a_iso, b_iso = isotropic_wrist_angles()
        J_iso = wrist_by_construction(a_iso, b_iso)
        print(f"isotropic wrist: alpha = {math.degrees(a_iso):.2f} deg, beta = {math.degrees(b_iso):.1f} deg, "
              f"J J^T = \\n{J_iso @ J_iso.T}\\n w = {ix.manipulability(J_iso):.6f}, 8 sqrt3/9 = {8 * s3 / 9:.6f}")

        # any 3 x 4 with unit columns: w never exceeds 8 sqrt(3)/9 (random sample)
        rng = np.random.default_rng(0)
        R = rng.standard_normal((20_000, 3, 4))
        R /= np.linalg.norm(R, axis=1, keepdims=True)
        w_random = ix.manipulability(R)
        print("largest w of 20 000 random unit-column 3 x 4 Jacobians:", w_random.max())

        fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
        cs = axes[0].contourf(deg, deg, w_map.T, levels=24, cmap="viridis")
        fig.colorbar(cs, ax=axes[0], label="w = 2 sin(a/2) sin a sin b")
        axes[0].plot(math.degrees(a_iso), 90, "w*", ms=16, label="isotropic: w = 8 sqrt3/9")
        axes[0].plot(120, 120, "r^", ms=10, label="(7.16): w = 3 sqrt3/4")
        axes[0].legend(loc="lower center", fontsize=8)
        axes[0].set_xlabel("alpha [deg]")
        axes[0].set_ylabel("beta [deg]")
        axes[0].set_title("Manipulability of the optimal wrist family (7.11)", fontsize=10)
        axes[1].hist(w_random, bins=80, color="tab:gray")
        axes[1].axvline(8 * s3 / 9, color="tab:red", ls="--", label="8 sqrt3 / 9")
        axes[1].set_xlabel("w of random unit-column 3 x 4 Jacobians")
        axes[1].legend()
        plt.show()
        """
    ),
    md(
        """
        ## 5.5 A wrist that can never be equally fault tolerant (7.17)–(7.18)

        Not every 4-joint wrist with |α₁| = |α₃| has an optimal configuration. Take the common
        design with all three twists 90°. We write it as a DH table (`ftpin.DHTable.standard`),
        emit a URDF (`ftpin.urdf.write`, which also writes an SRDF with the nominal posture) and
        let Pinocchio compute its Jacobian; the dissertation's closed form (7.17) and its canonical null vector
        (7.18) n_J = (s₃, −s₂c₃, c₂s₃, −s₂) must agree. Equal magnitudes of the four components
        would need c₂ = ±1 (from components 1 and 3) and then s₂ = 0 kills components 2 and 4:
        impossible. The map of min ρᵢ over (θ₂, θ₃) stays below 1/2 everywhere. It *approaches*
        1/2 only on the way into the singular postures θ₂ = 180°, θ₃ ∈ {0°, 180°} (there n_J → 0
        with its four components shrinking at the same rate): the closer ρ gets to 1/2, the
        smaller w, so the dissertation's remark that J(1, 1, 1, 1)ᵀ = 0 at θ₂ = 180°, θ₃ = 0 describes a
        singularity, not a fault-tolerant posture.
        """
    ),
    code(
        """
        t90 = DHTable.standard(alpha=[90, 90, 90, 0], a=[0] * 4, theta=[0] * 4, d=[0] * 4, degrees=True,
                               name="wrist_90_90_90")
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
        near = {e: w90.jacobian(np.radians([0.3, 180 - e, 180 - e, 0.0]), "orientation") for e in (10.0, 1.0, 0.1)}
        for e, Jn in near.items():
            print(f"theta2 = theta3 = 180 - {e:4}: min rho = {ix.worst_case(Jn, 1).value:.7f}, w = {ix.manipulability(Jn):.5f}")

        fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
        cs = axes[0].contourf(np.degrees(g), np.degrees(g), rho90.T, levels=20, cmap="viridis", vmax=0.5)
        fig.colorbar(cs, ax=axes[0], label="min_i rho_i")
        axes[0].set_xlabel("theta2 [deg]")
        axes[0].set_ylabel("theta3 [deg]")
        axes[0].set_title("90-90-90 wrist: never optimally fault tolerant", fontsize=10)
        axes[1].scatter(w90_map.ravel(), rho90.ravel(), s=3, alpha=0.4)
        axes[1].axhline(0.5, color="tab:red", ls="--")
        axes[1].set_xlabel("manipulability w")
        axes[1].set_ylabel("min_i rho_i")
        axes[1].set_title("rho near 1/2 only where w is near 0", fontsize=10)
        plt.show()
        """
    ),
    md(
        """
        ## 5.6 The DH table of the optimal wrist, as a URDF in Pinocchio

        For a spherical wrist a = d = 0 and the table holds only the twists and the joint angles
        of the design configuration. The twists follow from consecutive axes: 120°, 128.68°, 120°
        for (7.16), as in the dissertation's Table 7.1 (which prints α₃ = −120° with a different choice
        of the x axes; its θ column does not reproduce (7.16) under standard DH, docs/theory.md §5: ftpin's
        θ does, as Pinocchio confirms). The URDF is checked like every design: its Jacobian at the
        nominal configuration (from the SRDF) is (7.16), its position rows vanish (all axes meet
        at the tool point), and every ρᵢ is 1/2.
        """
    ),
    code(
        """
        table = wrist_dh(120.0, 120.0, degrees=True)
        print(table)
        urdf4, srdf4 = ftpin.urdf.write(table, workdir / "wrist4.urdf")
        w4 = ftpin.Arm.from_urdf(urdf4)
        J4 = w4.jacobian(w4.q_ref, "orientation")
        print("Pinocchio at q_nominal:\\n", J4)
        print("position rows:", np.abs(w4.jacobian(w4.q_ref, "position")).max(),
              "| rho_i:", ix.relative_manipulabilities(J4, 1))
        rep4 = ftpin.analyze(w4, task="orientation", failures=1)
        print(rep4)
        """
    ),
    md(
        """
        Each joint failed in turn: the red ring marks the locked joint, the ellipsoids are the
        *rotational* velocity ellipsoids (angular velocities per unit joint speed) before (blue)
        and after (purple) the failure. All four failures leave the same dexterity, w/2.
        """
    ),
    code(
        """
        scenes = []
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for j in w4.joint_names:
                scenes.append(FailureScene(w4, w4.q_ref, locked=[j], task="orientation", rotational=True, animate=False))
        for sc in scenes:
            print(sc.title)
            display(sc.show(mode="inline"))
        """
    ),
    md(
        """
        ## 5.7 Six joints: two failures (7.19)

        The 3 × 6 orientational Jacobian of chapter 5 (the six diagonals of an icosahedron as joint
        axes) is isotropic (J Jᵀ = 2I, the largest w for unit columns) *and* equally fault
        tolerant to any two failures: ρᵢ = 1/√2, ρᵢⱼ = 1/√5. The dissertation's (7.19), rounded to four
        decimals, and ftpin's exact `six_joint_wrist`:
        """
    ),
    code(
        """
        J719 = np.array([[0, -0.8910, 0.7671, -0.3502, -0.2005, 0.6746],
                         [0, 0.0788, 0.4600, -0.8231, 0.8717, -0.5873],
                         [1, -0.4472, -0.4472, -0.4472, -0.4472, -0.4472]])
        J6 = six_joint_wrist(math.atan2(0.0788, -0.8910))
        for name, M in (("(7.19)", J719), ("exact", J6)):
            print(f"{name:7s} J J^T = {np.round(M @ M.T, 4).tolist()}   rho_i in {np.round([ix.relative_manipulabilities(M, 1).min(), ix.relative_manipulabilities(M, 1).max()], 4)}"
                  f"   rho_ij in {np.round([ix.relative_manipulabilities(M, 2).min(), ix.relative_manipulabilities(M, 2).max()], 4)}")
        print("max |exact - (7.19)| =", np.abs(J6 - J719).max())
        """
    ),
    md(
        """
        ## Summary

        * With r = 1 the optimum is ρᵢ = 1/√n; for a 4-joint wrist, unit axes summing to zero.
        * The optimal wrists form a two-angle family (7.11) with a closed-form SVD; α or β at 0 or
          180° is singular; α = 2 atan √2, β = 90° is isotropic and has the largest w = 8√3/9.
        * The 90-90-90 wrist has no optimally fault-tolerant configuration.
        * Six axes along the icosahedron's diagonals tolerate any two failures.

        ### Checks
        """
    ),
    code(
        """
        # --- (7.11) == the geometric construction (7.6)-(7.10) == (7.16) at alpha = beta = 120 deg
        assert np.allclose(J_c, J716, atol=1e-12) and np.allclose(J_f, J_c, atol=1e-12)
        for a_deg, b_deg in ((35.0, 70.0), (150.0, 20.0), (100.0, 160.0)):
            assert np.allclose(wrist_jacobian(a_deg, b_deg, degrees=True),
                               wrist_by_construction(math.radians(a_deg), math.radians(b_deg)), atol=1e-12)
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
        assert all(math.isclose(rep4.failure(locked=[j]).reduced_manipulability, 3 * s3 / 8, rel_tol=1e-9)
                   for j in w4.joint_names)
        assert [sc.locked for sc in scenes] == [(j,) for j in w4.joint_names]
        # --- (7.19): isotropic, rho_i = 1/sqrt2, rho_ij = 1/sqrt5 (exact; the dissertation's rounded to 1e-3)
        assert np.allclose(J6 @ J6.T, 2 * np.eye(3), atol=1e-12)
        assert np.allclose(ix.relative_manipulabilities(J6, 1), 1 / math.sqrt(2), atol=1e-12)
        assert np.allclose(ix.relative_manipulabilities(J6, 2), 1 / math.sqrt(5), atol=1e-12)
        assert np.allclose(ix.relative_manipulabilities(J719, 2), 1 / math.sqrt(5), atol=1e-3)
        print("notebook 5: all checks passed")
        """
    ),
]


# ---------------------------------------------------------------------------- 06
NB06: list[Cell] = [
    md(
        """
        # 6 · Design your own: worst-case optimisation, the structure family, a second criterion

        Equal fault tolerance is rare (notebook 4). For most (m, n, f) the designer's question is
        still well posed: *which arm has the best worst case?* This notebook designs an arm for
        a task the dissertation's method cannot serve and walks through the choices a designer makes:

        1. the problem: maximise min_S ρ_S, a function of null(J) only (4.33)–(4.34), so a search
           over subspaces (the Grassmannian), with the bound (4.37) as a yardstick;
        2. the optimiser's answer, checked against random search, against a known equal design,
           and against a closed form it turns out to have;
        3. the answer realised as an arm: DH table → URDF → Pinocchio;
        4. the **family** of arms with the same fault tolerance: column permutations give
           different manipulators, sign flips the same one (§5.4);
        5. picking one member by a **second criterion**: compactness, and how well the fault
           tolerance survives moving away from the design posture.

        The running example: **position a tool point (m = 3) with n = 5 revolute joints, any two
        of which may fail** (f = 2 = r). Reading time about 15 minutes.
        """
    ),
    code(
        """
        import itertools
        import math
        import tempfile
        import warnings
        from pathlib import Path

        import matplotlib.pyplot as plt
        import numpy as np

        import ftpin
        from ftpin import indices as ix
        from ftpin.design import (
            equal_ft_existence,
            flip_joint,
            optimize_design,
            optimize_null_space,
            preserved_rows,
            structure_family,
            structure_signature,
            synthesize,
        )
        from ftpin.viz import FailureScene

        %matplotlib inline
        np.set_printoptions(precision=4, suppress=True)
        workdir = Path(tempfile.mkdtemp(prefix="ftpin_nb06_"))
        m, n, f = 3, 5, 2
        print(equal_ft_existence(m, n, f).reason)
        print("bound (4.37): sqrt(C(2,2)/C(5,2)) =", ix.worst_case_bound(n, m, f))
        """
    ),
    md(
        """
        ## 6.1 The search space

        ρ_S depends on J only through its null space (4.33), so the design variable is an
        r-dimensional subspace of ℝⁿ, a point of the Grassmannian Gr(r, n). ftpin parametrises it
        by any full-rank n × r matrix X, with projector P = X(XᵀX)⁻¹Xᵀ and ρ_S² = det P[S, S]
        (4.34). The worst case min_S ρ_S is not smooth (the minimising set switches), so
        `optimize_null_space` first maximises a smooth soft-min with exact gradients from several
        seeded random starts, then polishes with a constrained solve (max t subject to
        ρ_S² ≥ t for every S). It is deterministic given the random seed.
        """
    ),
    code(
        """
        res = optimize_null_space(m, n, f, seed=0, restarts=8)
        print(f"optimum found: {res.value:.10f}   bound: {res.bound:.10f}   gap: {res.gap:.4f}")
        print("worst case reached from each start:", np.round(res.start_values, 10))
        rho_opt = ix.relative_manipulabilities(res.jacobian, 2)
        print("its ten two-failure indices:", np.round(np.sort(rho_opt), 6))

        # the obvious alternative: random search over null spaces
        rng = np.random.default_rng(1)
        X = rng.standard_normal((50_000, n, n - m))
        Jr = np.swapaxes(np.linalg.qr(X, mode="complete")[0][..., n - m:], -1, -2)   # rows span null(X)^perp
        random_worst = ix.worst_case(Jr, 2).value
        print(f"best of 50 000 random designs: {np.nanmax(random_worst):.6f}")

        fig, ax = plt.subplots(figsize=(8, 3.6))
        ax.hist(random_worst, bins=100, color="tab:gray", label="random null spaces")
        ax.axvline(res.value, color="tab:green", lw=2, label=f"optimiser {res.value:.4f}")
        ax.axvline(res.bound, color="tab:red", ls="--", label=f"bound (4.37) {res.bound:.4f}")
        ax.set_yscale("log")
        ax.set_xlabel("worst two-failure relative manipulability")
        ax.legend()
        plt.show()
        """
    ),
    md(
        """
        The optimiser beats 50 000 random designs by a wide margin and stays below the bound:
        no equal design exists, and the bound is not attained. Two checks of the optimiser itself:

        * where an equal design *does* exist it must find it: for (3, 6, 2) the answer is 1/√5
          (notebook 4);
        * for r = 2 the answer has a recognisable form. The rows of N are n vectors in the plane
          and ρᵢⱼ = |det[nᵢ; nⱼ]| = |nᵢ||nⱼ| |sin(φᵢ − φⱼ)| is the area they span. Equal norms
          √(r/n) and the n lines spread evenly, π/n apart, give min ρᵢⱼ = (2/n) sin(π/n): for
          n = 5, (2/5) sin 36° = 0.23511. (Among n lines two are at most π/n apart, which makes
          this plausible; we do not prove it here, but the optimiser reproduces it for n = 4 … 7.)

        The same cell also shows how close other tasks without an equal design get to their
        bound: planar positioning with 5 joints and a 4-D task with 7 joints come within a few
        percent, a fully spatial 8-joint arm reaches only about half of it.
        """
    ),
    code(
        """
        eq = optimize_null_space(3, 6, 2, seed=0, restarts=4)
        print(f"(3, 6, 2): {eq.value:.10f}   1/sqrt5 = {1 / math.sqrt(5):.10f}")
        closed = {}
        for nn in (4, 5, 6, 7):
            closed[nn] = optimize_null_space(nn - 2, nn, 2, seed=0, restarts=4).value
            print(f"r = 2, n = {nn}: optimiser {closed[nn]:.10f}   (2/n) sin(pi/n) = {2 / nn * math.sin(math.pi / nn):.10f}")

        # how far from the bound other tasks without an equal design end up (two failures)
        others = {(mm, nn): optimize_null_space(mm, nn, 2, seed=0, restarts=3) for mm, nn in ((2, 5), (4, 7), (6, 8))}
        for (mm, nn), o in others.items():
            print(f"(m, n) = ({mm}, {nn}): best worst case {o.value:.4f}, bound {o.bound:.4f} ({o.value / o.bound:.0%} of it)")

        Nopt = ix.null_space(res.jacobian)                      # (5, 2): the rows are points in the plane
        ang = np.degrees(np.arctan2(Nopt[:, 1], Nopt[:, 0])) % 180
        print("row norms of N:", np.linalg.norm(Nopt, axis=1), " sqrt(2/5) =", math.sqrt(2 / 5))
        print("directions of the rows (mod 180 deg), sorted:", np.sort(ang), " gaps:", np.diff(np.sort(ang)))
        """
    ),
    md(
        """
        ## 6.2 From the optimal null space to an arm

        Any J with the optimal null space has the same fault tolerance; `optimize_design` picks
        one whose columns are valid joint lines for the position task (unit axes, moments
        orthogonal, docs/theory.md §5), synthesises the DH table and packages the design. We emit it as URDF
        and measure it in Pinocchio.
        """
    ),
    code(
        """
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            design = optimize_design(m, n, f, kind="position", seed=0)
        print(design.text())
        urdf, srdf = design.write(workdir / "optimal_3x5.urdf")
        arm = ftpin.Arm.from_urdf(urdf)
        J_arm = arm.jacobian(arm.q_ref, "position")
        rho_arm = ix.relative_manipulabilities(J_arm, 2)
        print(f"measured on the URDF in Pinocchio: worst two-failure rho = {rho_arm.min():.8f}")
        """
    ),
    md(
        """
        ## 6.3 The family: permutations make new arms, sign flips do not

        Permuting the columns of J permutes the rows of N, so every ρ_S is carried to the
        permuted set: **the same fault tolerance**. But the joints are then connected in a
        different order along the chain, so the DH table, the links and the arm are different
        (§5.4). Negating a column only reverses a joint axis: the same arm, with α_{j−1}, α_j
        shifted by 180° and θ_j, d_j negated. A 5-joint design has 5! = 120 orderings (and 2⁵
        sign patterns each, all equivalent). `ftpin.design.structure_family` enumerates them all
        from the lines of the nominal spatial Jacobian and groups them by their link parameters
        (|α|, a); to compare the members by more than that, we also synthesise each ordering's
        full DH table (the same five lines in space, joined in another order).
        """
    ),
    code(
        """
        J6 = design.table.jacobian()                           # (6, 5) lines of the nominal design
        fam = structure_family(J6)
        print(fam.text(limit=2))
        family = []
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for perm in itertools.permutations(range(n)):
                p = list(perm)
                syn = synthesize(J6[:3, p], kind="position", complement=J6[3:, p], name="member")
                family.append((perm, syn.table))
        length = np.array([sum(t.a) + sum(abs(x) for x in t.d) for _, t in family])
        signatures = {structure_signature(t, decimals=6) for _, t in family}
        print(len(family), "orderings,", len(signatures), "distinct DH tables up to axis reversals")
        print("total link length sum(a + |d|) from", length.min().round(3), "to", length.max().round(3), "m")

        # the section 5.4 rules, on one member each
        perm = (0, 1, 2, 4, 3)                                  # swap the last two joints
        t_swap = dict(family)[perm]
        kept = preserved_rows(perm)
        print("swap joints 4 and 5 -> unchanged DH rows (new, old):", kept)
        t_flip = flip_joint(design.table, 2)           # reverse the axis of joint 3
        print("flip joint 3: alpha_2, alpha_3 change by",
              np.round(np.degrees(np.subtract(t_flip.alpha, design.table.alpha))[1:3] % 360, 6),
              "deg; theta_3, d_3 ->", np.round([t_flip.theta[2], t_flip.d[2]], 4), "from",
              np.round([design.table.theta[2], design.table.d[2]], 4))
        """
    ),
    md(
        """
        ## 6.4 A second criterion

        All 120 structures have the same worst case at the design posture, so fault tolerance
        alone cannot choose. Two criteria a designer cares about:

        * **compactness**: the total link length Σ(aᵢ + |dᵢ|) of the DH table;
        * **robustness of the fault tolerance**: the design is optimal at one posture; how much
          of it is left when the joints move away? We average the worst two-failure ρ over 60
          random postures within about ±15° of the nominal one. This *does* depend on the order
          of the joints, because the order decides how the lines move with q.
        """
    ),
    code(
        """
        rng = np.random.default_rng(7)
        dQ = np.radians(15.0) * rng.standard_normal((60, n))
        robust = np.empty(len(family))
        for k, (_, t) in enumerate(family):
            Js = np.stack([t.jacobian(t.q_nominal + dq)[:3] for dq in dQ])
            robust[k] = np.nanmean(ix.worst_case(Js, 2).value)
        best = int(np.argmax(robust))
        compact = int(np.argmin(length))
        pareto = [k for k in range(len(family)) if not np.any((length < length[k]) & (robust > robust[k]))]
        print(f"most robust: order {family[best][0]}, mean worst rho {robust[best]:.4f}, length {length[best]:.3f} m")
        print(f"most compact: order {family[compact][0]}, mean worst rho {robust[compact]:.4f}, length {length[compact]:.3f} m")
        for k in sorted(pareto, key=lambda k: length[k]):
            print(f"  Pareto member: order {family[k][0]}, length {length[k]:.3f} m, mean worst rho {robust[k]:.4f}")

        fig, ax = plt.subplots(figsize=(7, 4.5))
        ax.scatter(length, robust, s=18, color="tab:gray", label="the 120 orderings")
        ax.scatter(length[pareto], robust[pareto], s=40, color="tab:orange", label="Pareto front")
        ax.scatter([length[best]], [robust[best]], s=120, marker="*", color="tab:green", label="most robust", zorder=3)
        ax.axhline(res.value, color="tab:red", ls="--", lw=1, label="worst case at the design posture")
        ax.set_xlabel("total link length sum(a + |d|) [m]")
        ax.set_ylabel("mean worst two-failure rho, +-15 deg")
        ax.legend(fontsize=8)
        plt.show()
        """
    ),
    md(
        """
        No member keeps the design-posture optimum once the joints move (all points lie well
        below the dashed line: a local optimum is local), but the orderings differ widely in how
        much they keep: the best about 1.7 times as much as the worst. The few Pareto-optimal members are the real candidates; which
        one to build is a judgement (here a member almost as robust as the best is about half as
        long). We take the most robust one. The chosen arm, emitted and shown with its worst pair
        of locked joints at the design posture. Only in an equal design are all pairs equally bad; here five of the ten pairs
        attain (2/5) sin 36° and the other five (2/5) sin 72° ≈ 0.380 (the rows of N are 36° or
        72° apart). The single failures, by contrast, are all equal: every ρᵢ = √(2/5), the
        bound for f = 1, so the optimum is equally fault tolerant to one failure. With two joints
        locked, r − f = 0: no self-motion is left, and the report says so.
        """
    ),
    code(
        """
        chosen = family[best][1].replace(name="ftpin_chosen_3x5")
        urdf_c, _ = ftpin.urdf.write(chosen, workdir / "chosen_3x5.urdf")
        arm_c = ftpin.Arm.from_urdf(urdf_c)
        J_c = arm_c.jacobian(arm_c.q_ref, "position")
        rep_c = ftpin.analyze(arm_c, task="position", failures=2)
        print(rep_c)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            scene = FailureScene.worst_failure(arm_c, arm_c.q_ref, 2, task="position")
        print(scene.summary.to_text())
        scene.show(mode="inline")
        """
    ),
    md(
        """
        ## Summary

        * Where no equal design exists, maximise the worst case over null spaces; report it next
          to the bound (4.37). For 5 joints positioning a point against any two failures:
          (2/5) sin 36° ≈ 0.2351 against a bound of 0.3162.
        * Check an optimiser where the answer is known (1/√5 for (3, 6, 2)) and against random
          search.
        * Column permutations of a design give a family of different arms with the same local
          fault tolerance; sign flips give the same arm. Choose among them by what fault
          tolerance alone does not see: size, and how the tolerance holds up away from the
          design posture.

        ### Checks
        """
    ),
    code(
        """
        s36 = 2 / 5 * math.sin(math.pi / 5)
        # --- the optimum: below the bound, equal to the closed form (2/n) sin(pi/n) for r = 2
        assert res.value <= res.bound + 1e-12 and res.gap > 0.05
        assert math.isclose(res.value, s36, abs_tol=1e-6) and math.isclose(s36, 0.2351141, abs_tol=1e-7)
        assert all(math.isclose(closed[nn], 2 / nn * math.sin(math.pi / nn), abs_tol=1e-6) for nn in closed)
        assert np.allclose(np.linalg.norm(Nopt, axis=1), math.sqrt(2 / 5), atol=1e-5)
        assert np.allclose(np.diff(np.sort(ang)), 36.0, atol=1e-3)
        # --- the optimiser finds the equal design where it exists, and beats random search
        assert math.isclose(eq.value, 1 / math.sqrt(5), abs_tol=1e-6)
        assert np.nanmax(random_worst) < res.value
        assert all(0 < o.value < o.bound - 1e-3 for o in others.values())   # none of them is equal
        # --- the emitted URDF, measured in Pinocchio, has the designed worst case
        assert math.isclose(rho_arm.min(), res.value, abs_tol=1e-6)
        # --- every member of the family keeps the fault tolerance at its nominal posture
        ref = np.sort(ix.relative_manipulabilities(J6[:3], 2))
        for _, t in family[::7]:
            assert np.allclose(np.sort(ix.relative_manipulabilities(t.jacobian()[:3], 2)), ref, atol=1e-8)
        # --- section 5.4: a sign flip is the same arm (rule on alpha, theta, d; same rho),
        #     kept-in-order rows are unchanged by a permutation
        assert np.allclose(np.degrees(np.subtract(t_flip.alpha, design.table.alpha))[1:3] % 360, 180.0, atol=1e-6)
        assert math.isclose(t_flip.theta[2], -design.table.theta[2], abs_tol=1e-9)
        assert math.isclose(t_flip.d[2], -design.table.d[2], abs_tol=1e-9)
        assert np.allclose(np.sort(ix.relative_manipulabilities(t_flip.jacobian()[:3], 2)), ref, atol=1e-8)
        assert structure_signature(t_flip, decimals=6) == structure_signature(design.table, decimals=6)
        assert len(signatures) == 120 and fam.structures == 120 and fam.variants == 120 * 2**5
        for new, old in kept:
            assert np.allclose([t_swap.alpha[new], t_swap.a[new], t_swap.d[new]],
                               [design.table.alpha[old], design.table.a[old], design.table.d[old]], atol=1e-6)
        # --- the chosen arm: the most robust member, emitted; Pinocchio agrees with its DH table
        assert robust[best] == robust.max() and best in pareto and robust.max() > 1.5 * robust.min()
        assert np.allclose(J_c, chosen.jacobian()[:3], atol=1e-9)
        assert math.isclose(rep_c.worst_case[2].relative_manipulability, res.value, abs_tol=1e-6)
        assert len(scene.locked) == 2 and "<script src=" not in scene.to_html()
        print("notebook 6: all checks passed")
        """
    ),
]

# ---------------------------------------------------------------------------- 07
NB07: list[Cell] = [
    md(
        """
        # 7. The failure-tolerant workspace

        Local indices (notebooks 1-6) say how well an arm moves *at* a configuration. The
        global question is: **if a joint locks somewhere during the work, can the arm still
        reach every point of the task?** The answer is the failure-tolerant workspace (FTW,
        docs/theory.md section 7):

        * artificial limits A_i inside the physical limits Phi_i, kept before any failure;
        * W = x(A), the pre-failure workspace;
        * W_k(theta) = x(q_k = theta, other joints anywhere in Phi): joint k locked at theta;
        * FTW = W intersected with W_k(theta) for every joint k and every theta in A_k.
        """
    ),
    code(
        """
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
        """
    ),
    md(
        """
        With full-circle artificial limits the FTW of the equal-link 3R is **empty**: joint 2
        may lock at 180 degrees, folding link 2 onto link 1, and then only the disk |p| <= 1
        is left; locked at 0 it leaves the annulus 1 <= |p| <= 3. Only the circle |p| = 1 is
        in both. Limiting the joints *before* a failure is what buys fault tolerance.

        ## Optimal artificial limits

        `ftpin workspace optimize planar3r` (or `ftpin.workspace.optimal_limits`) searches
        the limits that maximise the FTW: random multi-start, then a Nelder-Mead polish. For
        the equal-link 3R it finds symmetric limits of about +-16 deg, +-109 deg and +-113 deg.
        The search takes minutes; here we evaluate its result and compare it with random
        limits.
        """
    ),
    code(
        """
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
        """
    ),
    md(
        """
        ![FTW](ftw_planar3r.png)

        ## Two methods that check each other

        The planar 3R has closed forms (each W_k(theta) is an annulus); any other arm uses
        the general method: task-space cells hit by joint-space samples, lock angles cut into
        bins. Its lock-angle tables count every cell that *meets* a set, an over-estimate by
        part of the boundary band that shrinks with the cell size.
        """
    ),
    code(
        """
        coarse = failure_tolerant_workspace(arm, best, resolution=0.08, method="sampled")
        fine = failure_tolerant_workspace(arm, best, resolution=0.04, method="sampled")
        exact = opt
        print("exact %.3f, sampled 8 cm %.3f, 4 cm %.3f m^2" % (
            exact.ftw_measure, coarse.ftw_measure, fine.ftw_measure))
        """
    ),
    md(
        """
        ## The Panda

        The same call works for any URDF; for a 3-D task the measure is a volume. Joint 7 of
        the Panda turns about the flange axis, which passes through the tool point, so its
        failure costs nothing; a locked base joint only rotates the rest of the workspace,
        which the method exploits.
        """
    ),
    code(
        """
        panda = ftpin.Arm.from_example("panda")
        pw = failure_tolerant_workspace(panda, resolution=0.15)
        print(pw.summary())
        """
    ),
    md(
        """
        ## Probability of task completion

        Joints fail independently with probability p_i during the task and lock at an
        unknown angle. A point is completed if no joint fails, or if one fails and the point
        is tolerant to it: P(x) = prod(1 - p) + sum over tolerated joints k of
        p_k prod_{j != k}(1 - p_j).
        """
    ),
    code(
        """
        cm = completion_probability(opt, 0.05)
        cm.plot("completion_planar3r.png", force=True)
        print("P over W: mean %.4f, min %.4f" % (cm.mean, cm.minimum))
        """
    ),
    md("![completion](completion_planar3r.png)"),
    code(
        """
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
        """
    ),
]


NOTEBOOKS: dict[str, list[Cell]] = {
    "01_measures.ipynb": NB01,
    "02_locked_vs_free.ipynb": NB02,
    "03_any_urdf.ipynb": NB03,
    "04_equally_fault_tolerant.ipynb": NB04,
    "05_wrist.ipynb": NB05,
    "06_design_your_own.ipynb": NB06,
    "07_failure_tolerant_workspace.ipynb": NB07,
}


def build(names: list[str] | None = None, out_dir: Path | None = None) -> list[Path]:
    """Write the notebooks (all, or those whose file name starts with one of ``names``).

    Args:
        names: File-name prefixes to build (e.g. ``["01", "02"]``); default all.
        out_dir: Folder to write to; default this folder (``notebooks/``).

    Returns:
        The paths written.
    """
    written = []
    for fname, cells in NOTEBOOKS.items():
        if names and not any(fname.startswith(n) for n in names):
            continue
        nb = new_notebook(
            cells=[
                new_markdown_cell(src) if kind == "md" else new_code_cell(src)
                for kind, src in cells
            ]
        )
        nb.metadata["kernelspec"] = {
            "name": "python3",
            "display_name": "Python 3",
            "language": "python",
        }
        nb.metadata["language_info"] = {"name": "python"}
        for cell in nb.cells:
            cell.pop("id", None)
        nb.nbformat, nb.nbformat_minor = 4, 4
        path = (HERE if out_dir is None else Path(out_dir)) / fname
        nbformat.write(nb, path)
        written.append(path)
    return written


def main(argv: list[str] | None = None) -> int:
    """Command line: ``python notebooks/_build.py [prefix ...]``."""
    for path in build(list(argv if argv is not None else sys.argv[1:])):
        print("wrote", path.relative_to(HERE.parent))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
