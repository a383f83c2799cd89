"""Bounds on every input, enforced before work starts.

Each limit is a module constant with its unit in the comment. A message that refuses an input
names the limit, what the input would cost, and how to raise it where raising makes sense
(see :func:`limit_error`). The README's "Limits" section lists them.
"""

from __future__ import annotations

from ftpin.errors import LimitError


def limit_error(
    what: str, value: object, limit: str, *, unit: str = "", hint: str = ""
) -> LimitError:
    """A :class:`LimitError` saying ``what`` is ``value`` and over ``ftpin.limits.<limit>``."""
    bound = globals()[limit]
    u = f" {unit}" if unit else ""
    text = f"{what} is {value}{u}, over the limit of {bound}{u} (ftpin.limits.{limit})"
    if hint:
        text += f"; {hint}"
    return LimitError(text, limit=limit, value=value, bound=bound)


# --- files and parsers (io) ------------------------------------------------------------------
# Every input file must be a regular file (no FIFO, device or directory); it is stat-ed before
# it is opened and at most its limit + 1 bytes are ever read.

MAX_URDF_BYTES: int = 16 * 1024 * 1024
"""Bytes per URDF file [B]. The largest URDF in example-robot-data (TIAGo dual) is 211 kB; a
star of 2 000 fixed links (the link limit below) is about 400 kB."""

MAX_SRDF_BYTES: int = 16 * 1024 * 1024
"""Bytes per SRDF file [B] (example-robot-data's largest is 121 kB)."""

MAX_TABLE_FILE_BYTES: int = 16 * 1024 * 1024
"""Bytes per DH table file (.csv, .json, .yaml) [B]; a table is a few hundred bytes a row."""

MAX_JACOBIAN_FILE_BYTES: int = 16 * 1024 * 1024
"""Bytes per design-Jacobian file (.json, .csv, .npy) [B]; a 6 x 7 Jacobian is under 2 kB."""

MAX_CONFIGURATIONS_FILE_BYTES: int = 256 * 1024 * 1024
"""Bytes per configurations file (.npy, .csv, .txt, .json) [B]: 4.4 million 7-joint
configurations as float64 ``.npy``."""

MAX_NPY_HEADER_BYTES: int = 10_000
"""Bytes of a ``.npy`` header [B] (numpy's own default ``max_header_size``); a real header is
about 128 bytes."""

MAX_NESTING_DEPTH: int = 32
"""Nesting depth of lists and mappings in a JSON or YAML input file; a DH table or a Jacobian
nests 3 deep. (Python's parsers raise ``RecursionError`` at about 1 000.)"""

MAX_DOCUMENT_VALUES: int = 1_000_000
"""Values (scalars, lists, mappings) in one YAML document once its aliases are expanded. A
YAML of about 500 bytes of nested aliases ("billion laughs") stands for 10^9 values and hung
``read_table``; a DH table has about 20 values a row."""

MAX_NAME_CHARS: int = 1_000
"""Characters of one name in a URDF or SRDF (robot, link, joint, material, group state); a
longer name is refused (it would be repeated in every message and frame name)."""

MAX_NUMBER_CHARS: int = 100
"""Characters of one number in any input file (JSON, YAML, CSV, text, URDF/SRDF attributes):
a float64 needs at most 24 (``-2.2250738585072014e-308``). Python refuses integers of over
4 300 digits with a ``ValueError``."""

MAX_CSV_LINE_CHARS: int = 65_536
"""Characters of one line of a CSV or text input file (a table row, a Jacobian row, a
configuration); a row of 200 float64 values is under 5 000. Kept below the csv module's field
limit of 131 072, past which it raises ``_csv.Error``."""

# --- arms and URDF size (io, arm) ------------------------------------------------------------

MAX_URDF_JOINTS: int = 128
"""Moving (non-fixed) joints per URDF, hence per arm; checked before Pinocchio sees the URDF.
The largest URDF in example-robot-data, TIAGo dual with its two hands, has 101.

Measured on the 2-core, 23 GB development machine (a serial chain of revolute joints, peak
memory of the process): ``pinocchio.buildModelFromXML`` + ``createData`` takes 1.0 s and
150 MB at 100 joints, 1.9 s and 605 MB at 200, 7.6 s and 1.8 GB at 300 (about the cube of the
joint count; 4.2 GB at 400, a segfault from about 4 000); ``ftpin.Arm.from_urdf`` takes 1.8 s
and 160 MB at 100 joints, 4.3 s and 620 MB at 200. Real arms have 6 to 50 joints."""

MAX_URDF_LINKS: int = 2_000
"""Links per URDF (fixed links included); checked before Pinocchio sees the URDF.

Measured as above with a star of fixed links: Pinocchio builds 1 000 links in 0.9 s, 5 000 in
1.6 s and 20 000 in 10 s (about quadratic; over a minute at 100 000); ftpin's checks and
``Arm.from_urdf`` take 0.7 s and 0.3 s at 2 000. The largest URDF in example-robot-data
(TIAGo dual) has 130 links."""

MAX_LINK_MASS: float = 1e6
"""Mass of one link [kg] for dynamic indices; a heavier link is listed in
``UrdfInfo.dynamics_problems`` (dynamic indices unavailable, kinematics unaffected). A mass of
1e308 is finite but overflows float64 in the joint-space inertia matrix (its SVD fails)."""

MAX_LINK_INERTIA: float = 1e6
"""Largest entry of one link's rotational inertia [kg m^2] for dynamic indices; as
:data:`MAX_LINK_MASS`."""


# --- analysis: configurations, failure sets, samples -----------------------------------------
MAX_SAMPLE_VALUES: int = 50_000_000
"""Joint values one ``Arm.sample`` call returns (count x n; 8 bytes each: 400 MB) [values]."""

MAX_FAILURE_SETS: int = 200_000
"""Failure sets of one analysis: sum over k = 1..f of C(n, k) (each set is analysed locked
and free-swinging at every configuration; a single-configuration report holds two result
objects per set) [sets]."""

MAX_BATCH_MB: int = 2_000
"""Memory the :class:`~ftpin.analysis.Report` of a batch may keep, estimated before work
starts from its arrays per configuration (q, J, H and four numbers per failure) [MB]; larger
batches stream with ``iter_analyze`` or ``sample_statistics``."""

MAX_STATISTICS_MB: int = 2_000
"""Memory the exact quantiles of the sample statistics keep: one float64 per configuration and
summary index [MB]. Above it, ``sample_statistics`` keeps quantile sketches instead (relative
error 0.001, memory independent of N); asking for exact quantiles there is refused."""

MAX_MAP_GRID_POINTS: int = 4_000_000
"""Grid points of one configuration map (gx x gy) [configurations]."""

MAX_CONFIGURATIONS: int = 100_000_000
"""Configurations of one statistics run (``ftpin analyze --samples N``) [configurations]: about
10 minutes on one core for the Panda at f = 2 (1e6 take 6.3 s); run larger studies as several
runs with different seeds."""

MAX_SEED: int = 2**64 - 1
"""Largest random seed [1]; a seed is an integer 0..2**64 - 1 (numpy's generators take
non-negative integers only)."""

# --- physics: batches, free fall ------------------------------------------------------------

MAX_PHYSICS_VALUES: int = 20_000_000
"""Numbers in the largest array of one batched call of :mod:`ftpin.physics`: configurations x
joints (holding torques), x joints² (arrest: the inertia matrices), x 6 x max(joints, locked
sets) (velocity jumps); 160 MB as float64 [values]. 10^5 configurations of a 7-joint arm
need 7e5 numbers for their holding torques."""

MAX_HOLDING_SAMPLES: int = 10_000_000
"""Configurations one holding workspace samples (``ftpin.physics.holding_workspace``)
[samples]: a cell id and a holding margin each (16 B), 160 MB at the limit."""

MAX_FALL_TIME: float = 60.0
"""Horizon of a free fall (``ftpin.physics.free_fall``) [s]."""

MAX_FALL_STEPS: int = 1_000_000
"""RK4 steps of one free fall: horizon / h at the step h, twice as many at h/2 (the error
estimate), 3 horizon / h in all [steps]."""

# --- design: optimiser restarts, sizes, families ---------------------------------------------

MAX_RESTARTS: int = 1_000
"""Random starts of the optimiser and of the realisation search [starts]."""

MAX_DESIGN_JOINTS: int = 32
"""Joints n of a designed (optimised or equally fault-tolerant) m x n Jacobian [joints]."""

MAX_DESIGN_FAILURE_SETS: int = 20_000
"""Failure sets C(n, f) the worst-case optimiser evaluates at every step [sets]."""

MAX_POLISH_ITERATIONS: int = 10_000
"""SLSQP iterations of the optimiser's polish step [iterations]."""

MAX_FAMILY_JOINTS: int = MAX_URDF_JOINTS
"""Joints of a structure family's design [joints]."""

MAX_FAMILY_PERMUTATIONS: int = 362_880
"""Column permutations a structure family enumerates (9!; more are sampled) [permutations]."""

MAX_FAMILY_SAMPLES: int = 1_000_000
"""Column permutations a structure family samples when it does not enumerate [samples]."""

MAX_FAMILY_ENTRIES: int = 20_000_000
"""Sampled permutations times joints a structure family holds in memory (about 0.5 GB)
[entries]."""

MAX_FAMILY_GROUPS: int = 1_000_000
"""Structures a structure family returns (its ``limit``, also ``ftpin design family
--limit``) [structures]."""

# --- viewer: swing time, animation frames, HTML size ------------------------------------------

MAX_SWING_TIME = 60.0  # [s] simulated time of a free-swinging animation
MAX_FRAME_RATE = 240.0  # [1/s] animation frame rate
MAX_ANIMATION_FRAMES = 7200  # frames of one animation part (swing time x frame rate)
MAX_SWING_STEPS = 1_000_000  # RK4 steps of one free swing (frames x substeps)
MAX_SELF_MOTION_STEPS = 10_000  # integration steps (= frames) of a self-motion, each way
MAX_MESH_BYTES = 50_000_000  # [B] one mesh file a view reads and embeds (Panda's largest: 1.7 MB)
MAX_SCREENSHOT_PIXELS = 16_384  # [px] screenshot width or height (16,384 x 16,384 RGBA is 1 GiB)

# --- workspace: grid cells, lock angles, samples ---------------------------------------------

MAX_WORKSPACE_CELLS = 40_000_000
"""Cells of a task-space grid (``ftpin.workspace``): the grid over the arm's reach at the
requested resolution [cells]. A 3-D grid of 2.5 cm cells over a 1.5 m reach has ~1.8e6."""

MAX_WORKSPACE_BYTES = 2 * 2**30
"""Memory of the per-cell lock-angle tables of the general workspace method [B]: cells of
W times lock-angle bins of every failure set (one byte each)."""

MAX_LOCK_BINS = 720
"""Lock-angle bins per joint (the resolution of the angle at which a joint locks) [bins]."""

MAX_WORKSPACE_SAMPLES = 2_000_000_000
"""Joint-space samples of one workspace computation [samples]."""

MAX_WORKSPACE_FILE_BYTES = 256 * 1024 * 1024
"""A workspace ``.npz`` file read back (``ftpin view --workspace``) [B]: compressed boolean
grids; the Panda's f = 2 grids at 2.5 cm take a few MB."""

MAX_VIEW_CELLS = 300_000
"""Workspace cells one view draws (W as points, the FTW as cubes) [cells]: each cube is 8
vertices and 12 triangles in the page (about 250 B), so 300,000 make a page of ~75 MB."""

MAX_RANKED_ARMS = 10_000
"""Arms (structures of a family) one ranking by workspace computes the FTW of [arms]: each
is a full workspace computation (about 0.5 s for a planar 3R at 10 cm cells), so 10,000 are
hours of work in one process."""

# --- motion: trajectories, tool paths, checks ------------------------------------------------

MAX_TRAJECTORY_SAMPLES = 100_000
"""Samples of one joint trajectory or tool path [samples] (a 1 kHz trajectory of 100 s); a
check tracks the rest of the path from every instant, so its work grows with the square."""

MAX_TRAJECTORY_DURATION = 86_400.0
"""Duration t_last - t_first of one trajectory or tool path [s] (a day)."""

MAX_TRAJECTORY_FILE_BYTES = 64 * 1024 * 1024
"""Bytes of one trajectory or tool-path file (.csv, .npy, .npz) [B]: 100,000 samples of 30
joints as text."""

MAX_CHECK_STEPS = 2_000_000
"""Path samples one trajectory check tracks: failure sets x instants x the samples after each
instant [samples]. One tracked sample of the Panda is two or three Pinocchio Jacobians and a
share of the batched Newton steps: about 15 us of CPU (benchmarks/bench_motion.py: 175,000
samples in 2.0-3.5 s of CPU on the shared 2-core development machine), so the bound is about
half a minute of CPU there; check fewer instants (``instants=``) or a shorter trajectory."""

MAX_LOCK_TESTS = 2_000_000
"""(Task point, lock angle) pairs one safe-lock-angles run tests: points x (the lock angles of
every joint + those of every pair for f = 2) [pairs]. Each is a few batched Newton steps from
sampled starts, tens of microseconds of CPU, so the bound is about a minute."""

# --- execution: workers, chunks -------------------------------------------------------------

MAX_WORKERS_PER_CORE: int = 4
"""Worker processes of a local Dask cluster (``workers=``, ``--workers``) per core of the
machine [workers per core]; for more, start a cluster and pass its scheduler."""

MAX_TASKS: int = 100_000
"""Chunks of one map on Dask (the scheduler spends about 1 ms on each) [chunks]."""

# --- xacro (io.xacro): what expanding one .xacro file may read and do ------------------------
# Every file it reads is bounded by MAX_URDF_BYTES, and so is the URDF it expands to.

MAX_XACRO_FILES: int = 500
"""Files one xacro expansion reads (the file, its includes and YAML files) [files]; a ROS arm
description reads 5 to 30."""

MAX_XACRO_INCLUDE_DEPTH: int = 32
"""Nesting of ``<xacro:include>`` (an include of an include ...) [levels]."""

MAX_XACRO_MACRO_CALLS: int = 20_000
"""Macro instantiations of one expansion [calls]: a ROS arm description makes tens to a few
thousand; a macro calling another twice, 15 levels deep, makes 32,767 (the expansion doubles
at each level) and is refused after about 5 s."""

MAX_XACRO_SECONDS: float = 30.0
"""Time one xacro expansion may take [s] (checked at each macro call and expression); a ROS
arm description takes well under a second."""

MAX_XACRO_VALUE_SIZE: int = 1_000_000
"""Elements of a string or list one xacro expression builds, and bytes of an integer
[elements]; checked before the value is built."""

#: Every limit above, and the error: computed, so that a new constant cannot be left out.
__all__ = [
    "LimitError",
    "limit_error",
    *sorted(name for name in tuple(globals()) if name.startswith("MAX_")),
]
