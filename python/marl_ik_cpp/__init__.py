"""marl_ik_cpp: model-free inverse kinematics by multi-agent reinforcement learning.

One Sarsa(lambda) agent per joint learns from a single global reward, over a
tile coding of the tip position in spherical coordinates (Ansari et al.,
BioRob 2016). Only observed tip positions are used: no Jacobian, no model.

>>> import marl_ik_cpp as mik
>>> arm = mik.Robot.planar(n_joints=6, length=1.0)
>>> res = mik.Solver(arm, mik.SolverConfig.paper_planar()).solve([0.5, 0.3], seed=1)
"""

from ._core import (
    OffsetMode,
    RangeMode,
    ReachBatch,
    ReachTask,
    Reward,
    Robot,
    SolveResult,
    Solver,
    SolverConfig,
    Status,
    TileCoder,
    TraceMode,
    __version__,
)
from . import targets

__all__ = [
    "OffsetMode",
    "RangeMode",
    "ReachBatch",
    "ReachTask",
    "Reward",
    "Robot",
    "SolveResult",
    "Solver",
    "SolverConfig",
    "Status",
    "TileCoder",
    "TraceMode",
    "__version__",
    "targets",
]
