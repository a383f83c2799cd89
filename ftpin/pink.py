"""Fault tolerance in pink's differential inverse kinematics: :class:`FaultToleranceTask`.

pink (``pip install "ftpin[ik]"``: pin-pink and the QP solver daqp) solves each IK step as a QP
over the configuration displacement dq; a task adds 1/2 ||J_e dq + gain e||^2 with its error e
and Jacobian J_e. Like pink's ``ManipulabilityTask``, this task asks the measure to grow:
e = -rate and J_e = grad m_p, the gradient of the smooth worst case of
:func:`ftpin.motion.measure_gradient` (docs/theory.md §10.3), so the QP trades
``J_e dq = gain x rate`` against the other tasks. In one line::

    tasks = [FrameTask("panda_hand_tcp", position_cost=1.0, orientation_cost=1.0),
             FaultToleranceTask("panda_hand_tcp", failures=1, measure="relative")]

The failure sets are those of the joints on the path from the root to ``frame`` (one-axis
joints); the measure uses the world-aligned Jacobian of the frame's origin.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ftpin.errors import FailureSetError, FtpinError, UnknownFrameError
from ftpin.motion import Measure, measure_gradient
from ftpin.motion.measures import check_measure
from ftpin.tasks import Task as TaskRows

try:
    from pink.tasks import Task as _PinkTask
except ImportError as exc:  # pragma: no cover - the extra is missing
    raise ImportError(
        f"ftpin.pink needs pin-pink and a QP solver ({exc}); pip install 'ftpin[ik]'"
    ) from None

__all__ = ["FaultToleranceTask"]

FloatArray = NDArray[np.float64]


class FaultToleranceTask(_PinkTask):  # type: ignore[misc]
    """A pink task that raises the worst-case fault tolerance of ``frame``.

    Args:
        frame: The tool frame (a frame of the pink configuration's model).
        failures: f, the size of the failure sets (1 <= f < joints on the path).
        measure: ``"relative"`` (worst-case relative manipulability) or ``"sigma"``
            (worst-case post-failure sigma_min, Groom et al. 1999).
        task: The task rows the measure is taken on (``"spatial"``, ``"position"``, ...).
        rate: The growth of the measure asked for per IK step [measure per step].
        cost: Weight of the task in the QP [cost / measure].
        gain: pink's task gain in [0, 1].
        lm_damping: pink's Levenberg-Marquardt damping.
    """

    def __init__(
        self,
        frame: str,
        failures: int = 1,
        measure: str = "relative",
        *,
        task: str = "spatial",
        rate: float = 0.1,
        cost: float = 1.0,
        gain: float = 1.0,
        lm_damping: float = 0.0,
    ) -> None:
        super().__init__(cost=cost, lm_damping=lm_damping, gain=gain)
        if not isinstance(frame, str):
            raise FtpinError(f"frame must be a frame name; got {frame!r}")
        if (
            isinstance(failures, bool)
            or not isinstance(failures, (int, np.integer))
            or failures < 1
        ):
            raise FailureSetError(f"failures must be an integer >= 1; got {failures!r}")
        self.frame = frame
        self.failures = int(failures)
        self.measure_name = check_measure(measure)
        self.rows = TaskRows.parse(task).indices
        self.rate = float(rate)
        self._path: tuple[int, int, NDArray[np.intp]] | None = None  # model id, frame, columns

    def _columns(self, model: pin.Model) -> tuple[int, NDArray[np.intp]]:
        """The frame id and the velocity columns of the joints on its path (checked once)."""
        if self._path is None or self._path[0] != id(model):
            if not model.existFrame(self.frame):
                raise UnknownFrameError(self.frame, [f.name for f in model.frames])
            fid = int(model.getFrameId(self.frame))
            joints = [int(j) for j in model.supports[int(model.frames[fid].parentJoint)] if j > 0]
            bad = [model.names[j] for j in joints if model.joints[j].nv != 1]
            if bad:
                raise FtpinError(
                    f"joints {bad} on the path to {self.frame!r} are not one-axis joints"
                )
            if not 1 <= self.failures < len(joints):
                raise FailureSetError(
                    f"failures must be in 1..{len(joints) - 1} for the {len(joints)} joints on "
                    f"the path to {self.frame!r}; got {self.failures}"
                )
            cols = np.array([model.joints[j].idx_v for j in joints], dtype=np.intp)
            self._path = (id(model), fid, cols)
        return self._path[1], self._path[2]

    def evaluate(self, configuration: Any) -> tuple[Measure, NDArray[np.intp], int]:
        """The measure with its gradient over the path's joints, their columns, and nv."""
        model = configuration.model
        fid, cols = self._columns(model)
        J = pin.getFrameJacobian(model, configuration.data, fid, pin.LOCAL_WORLD_ALIGNED)
        return (
            measure_gradient(J[:, cols], self.rows, self.measure_name, self.failures),
            cols,
            model.nv,
        )

    def measure(self, configuration: Any) -> float:
        """The worst case min_S m_S at ``configuration`` (what the task raises)."""
        return self.evaluate(configuration)[0].value

    def compute_error(self, configuration: Any) -> FloatArray:
        """e = [-rate]: the measure should grow by ``rate`` per step."""
        return np.array([-self.rate])

    def compute_jacobian(self, configuration: Any) -> FloatArray:
        """J_e (1, nv): the gradient of the smooth worst case m_p in the configuration's
        tangent space (0 in the columns of joints off the path)."""
        M, cols, nv = self.evaluate(configuration)
        out = np.zeros((1, nv))
        out[0, cols] = M.gradient
        return out

    def __repr__(self) -> str:
        return (
            f"FaultToleranceTask(frame={self.frame!r}, failures={self.failures}, "
            f"measure={self.measure_name!r}, rate={self.rate}, cost={self.cost})"
        )
