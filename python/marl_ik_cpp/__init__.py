"""marl_ik_cpp: model-free inverse kinematics by multi-agent reinforcement learning.

One Sarsa(lambda) agent per joint learns from a single global reward, over a
tile coding of the tip position in spherical coordinates (Ansari et al.,
BioRob 2016). Only observed tip positions are used: no Jacobian, no model.

>>> import marl_ik_cpp as mik
>>> arm = mik.Robot.planar(n_joints=6, length=1.0)
>>> res = mik.Solver(arm, mik.SolverConfig.paper_planar()).solve([0.5, 0.3], seed=1)
"""

import logging as _logging

from ._core import (
    LostMeasurement,
    OffsetMode,
    RangeMode,
    ReachBatch,
    ReachTask,
    Reward,
    Robot,
    RobotSpec,
    SolveResult,
    Solver,
    SolverConfig,
    Status,
    TileCoder,
    TraceMode,
    __version__,
)
from ._core import (  # the model-based reference (model_ik.hpp) and perturbed arms (perturbation.hpp)
    CorrectionSettings,
    ModelIkResult,
    ModelIkSettings,
    ModelIkStatus,
    dls_solve,
    kdl_lma_solve,
    model_ik_corrected,
    model_ik_solve,
    perturbed_robot,
)
from ._core import (  # poses and orientations (pose.hpp)
    angle_between,
    check_direction,
    check_pose,
    check_rotation,
    direction_error,
    pose_from_quaternion,
    quaternion_from_rotation,
    rotation_error,
    rotation_from_quaternion,
)
from ._core import NoiseEstimate, estimate_sensor_noise  # measuring the sensor noise (noise_estimate.hpp)
from . import targets

# The core's library messages (URDF loading warnings) go to this logger; they are
# shown only if the application configures logging (the CLI's --verbose does).
_logging.getLogger(__name__).addHandler(_logging.NullHandler())

__all__ = [
    "CorrectionSettings",
    "ModelIkResult",
    "ModelIkSettings",
    "ModelIkStatus",
    "NoiseEstimate",
    "OffsetMode",
    "RangeMode",
    "ReachBatch",
    "ReachTask",
    "Reward",
    "LostMeasurement",
    "Robot",
    "RobotSpec",
    "SolveResult",
    "Solver",
    "SolverConfig",
    "Status",
    "TileCoder",
    "TraceMode",
    "__version__",
    "angle_between",
    "check_direction",
    "check_pose",
    "check_rotation",
    "direction_error",
    "dls_solve",
    "estimate_sensor_noise",
    "kdl_lma_solve",
    "model_ik_corrected",
    "model_ik_solve",
    "perturbed_robot",
    "pose_from_quaternion",
    "quaternion_from_rotation",
    "rotation_error",
    "rotation_from_quaternion",
    "targets",
]
