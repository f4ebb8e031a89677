"""C++ core of marl_ik_cpp: model-free IK by multi-agent Sarsa(lambda).

Hand-written stub of python/src/bindings.cpp. Arrays come back as float64
NumPy arrays; array arguments accept anything NumPy can turn into float64.
"""

from collections.abc import Callable, Sequence
from typing import Any, ClassVar, SupportsFloat, SupportsIndex, SupportsInt, TypedDict, Union

import numpy
import numpy.typing
from typing_extensions import Unpack

__version__: str

_Float = Union[SupportsFloat, SupportsIndex]
_Int = Union[SupportsInt, SupportsIndex]
_Vector = numpy.typing.NDArray[numpy.float64]
_Matrix = numpy.typing.NDArray[numpy.float64]

class _ConfigFields(TypedDict, total=False):
    """The keyword arguments of SolverConfig() and SolverConfig.replace()."""

    tilings: int
    tiles: Sequence[int]
    offsets: OffsetMode
    ranges: RangeMode
    r_min: float
    r_max: float
    theta_min: float
    theta_max: float
    alpha: float
    epsilon: float
    lambda_: float
    gamma: float
    trace_mode: TraceMode
    trace_cutoff: float
    actions: Sequence[float]
    episodes: int
    steps: int
    target_radius: float
    reward_quantum: float
    reward_guided: bool
    greedy_after: int
    stop_on_convergence: bool
    divergence_limit: float
    max_seconds: float
    attempts: int

# --- enums ------------------------------------------------------------------

class Status:
    """Outcome of a solve."""

    __members__: ClassVar[dict[str, Status]]
    converged: ClassVar[Status]
    """A greedy episode reached the goal."""
    reached: ClassVar[Status]
    """The goal was reached, the policy did not converge."""
    not_reached: ClassVar[Status]
    """The budget ran out outside the target radius."""
    diverged: ClassVar[Status]
    """The weights blew up; the best pose so far is returned."""
    out_of_reach: ClassVar[Status]
    """The target is farther than the robot's reach."""
    time_limit: ClassVar[Status]
    """config.max_seconds ran out."""
    interrupted: ClassVar[Status]
    """The solve was stopped by the caller."""
    def __init__(self, value: _Int) -> None:
        """The member with this integer value."""
    def __eq__(self, other: object) -> bool:
        """True for the same member only (not for its integer value)."""
    def __ne__(self, other: object) -> bool:
        """Not equal to the same member."""
    def __hash__(self) -> int:
        """Hash of the integer value."""
    def __int__(self) -> int:
        """The integer value."""
    def __index__(self) -> int:
        """The integer value."""
    def __getstate__(self) -> int:
        """Pickle state: the integer value."""
    def __setstate__(self, state: _Int) -> None:
        """Restore from the integer value."""
    @property
    def name(self) -> str:
        """Member name: converged, reached, not_reached, diverged, out_of_reach, time_limit or interrupted."""
    @property
    def value(self) -> int:
        """Integer value of the member."""

class TraceMode:
    """Eligibility trace rule."""

    __members__: ClassVar[dict[str, TraceMode]]
    accumulating: ClassVar[TraceMode]
    """e += 1 (the paper, eq. 5)."""
    replacing: ClassVar[TraceMode]
    """e = 1, and the other actions' traces on those features are cleared."""
    def __init__(self, value: _Int) -> None:
        """The member with this integer value."""
    def __eq__(self, other: object) -> bool:
        """True for the same member only (not for its integer value)."""
    def __ne__(self, other: object) -> bool:
        """Not equal to the same member."""
    def __hash__(self) -> int:
        """Hash of the integer value."""
    def __int__(self) -> int:
        """The integer value."""
    def __index__(self) -> int:
        """The integer value."""
    def __getstate__(self) -> int:
        """Pickle state: the integer value."""
    def __setstate__(self, state: _Int) -> None:
        """Restore from the integer value."""
    @property
    def name(self) -> str:
        """Member name: accumulating or replacing."""
    @property
    def value(self) -> int:
        """Integer value of the member."""

class OffsetMode:
    """Displacement of the tilings."""

    __members__: ClassVar[dict[str, OffsetMode]]
    uniform: ClassVar[OffsetMode]
    """Tiling k is shifted by k/T of a tile in every dimension."""
    asymmetric: ClassVar[OffsetMode]
    """Tiling k is shifted by k*(1, 3, 5)/T of a tile, modulo one tile."""
    def __init__(self, value: _Int) -> None:
        """The member with this integer value."""
    def __eq__(self, other: object) -> bool:
        """True for the same member only (not for its integer value)."""
    def __ne__(self, other: object) -> bool:
        """Not equal to the same member."""
    def __hash__(self) -> int:
        """Hash of the integer value."""
    def __int__(self) -> int:
        """The integer value."""
    def __index__(self) -> int:
        """The integer value."""
    def __getstate__(self) -> int:
        """Pickle state: the integer value."""
    def __setstate__(self, state: _Int) -> None:
        """Restore from the integer value."""
    @property
    def name(self) -> str:
        """Member name: uniform or asymmetric."""
    @property
    def value(self) -> int:
        """Integer value of the member."""

class RangeMode:
    """Where the tile coder's ranges come from."""

    __members__: ClassVar[dict[str, RangeMode]]
    given: ClassVar[RangeMode]
    """r_min..r_max and theta_min..theta_max of the config."""
    estimate: ClassVar[RangeMode]
    """Sampled from the robot's forward kinematics."""
    def __init__(self, value: _Int) -> None:
        """The member with this integer value."""
    def __eq__(self, other: object) -> bool:
        """True for the same member only (not for its integer value)."""
    def __ne__(self, other: object) -> bool:
        """Not equal to the same member."""
    def __hash__(self) -> int:
        """Hash of the integer value."""
    def __int__(self) -> int:
        """The integer value."""
    def __index__(self) -> int:
        """The integer value."""
    def __getstate__(self) -> int:
        """Pickle state: the integer value."""
    def __setstate__(self, state: _Int) -> None:
        """Restore from the integer value."""
    @property
    def name(self) -> str:
        """Member name: given or estimate."""
    @property
    def value(self) -> int:
        """Integer value of the member."""

# --- robot ------------------------------------------------------------------

class Robot:
    """An immutable serial manipulator: a KDL chain, limits, rest pose, locked joints."""

    @staticmethod
    def planar(*, n_joints: _Int = 6, length: _Float = 1.0) -> Robot:
        """Planar arm in the x-y plane: n_joints equal links of total length [m], joints in [-pi, pi]."""
    @staticmethod
    def baxter_left_arm() -> Robot:
        """The shipped Baxter left arm, base -> left_gripper, rest = neutral pose, left_w2 locked."""
    @staticmethod
    def from_urdf(path: str, *, base_link: str, tip_link: str) -> Robot:
        """Chain base_link -> tip_link of a URDF file; limits from the file."""
    @staticmethod
    def from_urdf_string(xml: str, *, base_link: str, tip_link: str, source: str = "<urdf string>") -> Robot:
        """Same as from_urdf, from URDF text; source names it in error messages."""
    @staticmethod
    def baxter_left_arm_urdf() -> str:
        """The shipped Baxter left arm URDF text."""
    @staticmethod
    def continuum(
        *,
        sections: _Int = 3,
        section_length: _Float = 0.04,
        actuation: str = "bend",
        bend_max: _Float = 1.5707963267948966,
        tendon_radius: _Float = 0.01,
        stretch: _Float = 0.2,
        lengths: Sequence[_Float] | None = None,
        name: str = "",
    ) -> Robot:
        """Constant-curvature continuum arm (Webster & Jones 2010): 'bend' (theta, phi) or 'tendons' (3 lengths [m]) per section."""
    @staticmethod
    def continuum_preset(preset: str) -> Robot:
        """A named continuum arm: 'stiff_flop', '2x40' or '3x40'."""
    @staticmethod
    def from_function(
        fk: Callable[[numpy.typing.NDArray[numpy.float64]], numpy.typing.ArrayLike],
        lower: numpy.typing.ArrayLike,
        upper: numpy.typing.ArrayLike,
        *,
        rest: numpy.typing.ArrayLike | None = None,
        names: Sequence[str] | None = None,
        dims: _Int = 3,
        origin: numpy.typing.ArrayLike | None = None,
        reach: _Float | None = None,
        name: str | None = None,
    ) -> Robot:
        """An arm whose forward kinematics is a Python callable fk(q) -> tip [m], shape (3,) or (2,)."""
    def fk(self, q: numpy.typing.ArrayLike) -> _Vector:
        """Tip position [m] in the base frame, shape (3,), for joint values q [rad], shape (n_joints,)."""
    def points(self, q: numpy.typing.ArrayLike, *, per_section: _Int = 1) -> numpy.typing.NDArray[numpy.float64]:
        """The arm's shape at q [m], shape (K, 3): base, joint origins or section ends, the tip last."""
    @property
    def continuum_params(self) -> dict[str, Any] | None:
        """The keywords of Robot.continuum for a continuum arm, else None."""
    @property
    def function(self) -> Callable[..., Any] | None:
        """The fk callable given to Robot.from_function, else None."""
    @property
    def model_kind(self) -> str:
        """The forward model: 'kdl_chain', 'continuum' or 'function'."""
    @property
    def concurrent(self) -> bool:
        """False if solves on this robot run one at a time (a Python function)."""
    def with_rest(self, rest: numpy.typing.ArrayLike) -> Robot:
        """Copy with another rest pose [rad], shape (n_joints,), inside the limits."""
    def with_locked(self, joint_names: Sequence[str]) -> Robot:
        """Copy in which the named joints are locked at their rest value (all others free)."""
    def with_limits(self, lower: numpy.typing.ArrayLike, upper: numpy.typing.ArrayLike) -> Robot:
        """Copy with other joint limits, each shape (n_joints,); the rest pose is clamped into them."""
    @property
    def n_joints(self) -> int:
        """Movable joints in the chain (locked included)."""
    @property
    def n_active(self) -> int:
        """Unlocked joints: one learning agent each."""
    @property
    def joint_names(self) -> list[str]:
        """Joint names in chain order, length n_joints."""
    @property
    def lower(self) -> _Vector:
        """Lower joint limits [rad], shape (n_joints,)."""
    @property
    def upper(self) -> _Vector:
        """Upper joint limits [rad], shape (n_joints,)."""
    @property
    def rest(self) -> _Vector:
        """Rest pose [rad], shape (n_joints,)."""
    @property
    def locked(self) -> list[bool]:
        """Locked flag per joint, length n_joints."""
    @property
    def locked_joints(self) -> list[str]:
        """Names of the locked joints, in chain order."""
    @property
    def active_joints(self) -> list[int]:
        """Indices of the unlocked joints."""
    @property
    def is_planar(self) -> bool:
        """True for arms built by planar(): the tip moves in the x-y plane."""
    @property
    def reach(self) -> float:
        """Upper bound on the distance [m] from origin to the tip."""
    @property
    def origin(self) -> _Vector:
        """Origin of the first movable joint [m], shape (3,), the default tile-coder origin."""
    @property
    def base_link(self) -> str:
        """Base link name ("base" for planar arms)."""
    @property
    def tip_link(self) -> str:
        """Tip link name ("tip" for planar arms)."""
    @property
    def name(self) -> str:
        """Short name: "planar-6", "baxter_left_arm", the URDF file stem or robot name."""
    def __repr__(self) -> str:
        """Robot(name=..., n_joints=..., n_active=..., base_link=..., tip_link=...)."""

# --- config -----------------------------------------------------------------

class SolverConfig:
    """Every parameter of a solve. Setting a field validates it at once."""

    def __init__(self, **kwargs: Unpack[_ConfigFields]) -> None:
        """SolverConfig(**fields): the defaults are Table 1 of the paper; keywords set fields."""
    @staticmethod
    def paper_planar() -> SolverConfig:
        """Table 1 of the paper: the planar 6-DOF arm."""
    @staticmethod
    def paper_baxter() -> SolverConfig:
        """Table 3 of the paper: the Baxter left arm."""
    def validate(self) -> None:
        """Raise ValueError naming the first field out of range."""
    def to_dict(self) -> dict[str, Any]:
        """All fields as a dict of plain Python values (enums as their names, tiles as a tuple)."""
    def replace(self, **kwargs: Unpack[_ConfigFields]) -> SolverConfig:
        """A copy with the given fields changed (validated once, in any order)."""
    @staticmethod
    def from_dict(fields: dict[str, Any]) -> SolverConfig:
        """The config of to_dict(): enum fields may be given by name."""
    def __copy__(self) -> SolverConfig:
        """A copy."""
    def __deepcopy__(self, memo: dict[Any, Any]) -> SolverConfig:
        """A copy."""
    def __getstate__(self) -> dict[str, Any]:
        """Pickle state: to_dict()."""
    def __setstate__(self, state: dict[str, Any], /) -> None:
        """Restore from to_dict()."""
    def __repr__(self) -> str:
        """SolverConfig(tilings=..., tiles=..., alpha=..., ...)."""
    @property
    def tilings(self) -> int:
        """T, number of offset tilings (>= 1)."""
    @tilings.setter
    def tilings(self, value: _Int) -> None: ...
    @property
    def tiles(self) -> list[int]:
        """Tiles per tiling in (R, phi, theta), each >= 1."""
    @tiles.setter
    def tiles(self, value: Sequence[_Int]) -> None: ...
    @property
    def offsets(self) -> OffsetMode:
        """Tiling displacement: uniform or asymmetric."""
    @offsets.setter
    def offsets(self, value: OffsetMode) -> None: ...
    @property
    def ranges(self) -> RangeMode:
        """Spherical ranges: given (r_min..theta_max) or estimate."""
    @ranges.setter
    def ranges(self, value: RangeMode) -> None: ...
    @property
    def r_min(self) -> float:
        """[m] lower R of the tilings (ranges = given)."""
    @r_min.setter
    def r_min(self, value: _Float) -> None: ...
    @property
    def r_max(self) -> float:
        """[m] upper R of the tilings (ranges = given)."""
    @r_max.setter
    def r_max(self, value: _Float) -> None: ...
    @property
    def theta_min(self) -> float:
        """[rad] lower zenith angle (ranges = given)."""
    @theta_min.setter
    def theta_min(self, value: _Float) -> None: ...
    @property
    def theta_max(self) -> float:
        """[rad] upper zenith angle (ranges = given)."""
    @theta_max.setter
    def theta_max(self, value: _Float) -> None: ...
    @property
    def alpha(self) -> float:
        """Step size per active feature, in (0, 1]."""
    @alpha.setter
    def alpha(self, value: _Float) -> None: ...
    @property
    def epsilon(self) -> float:
        """Initial exploration rate, in [0, 1]."""
    @epsilon.setter
    def epsilon(self, value: _Float) -> None: ...
    @property
    def lambda_(self) -> float:
        """Trace decay lambda, in [0, 1]."""
    @lambda_.setter
    def lambda_(self, value: _Float) -> None: ...
    @property
    def gamma(self) -> float:
        """Discount, in [0, 1]."""
    @gamma.setter
    def gamma(self, value: _Float) -> None: ...
    @property
    def trace_mode(self) -> TraceMode:
        """accumulating (paper) or replacing traces."""
    @trace_mode.setter
    def trace_mode(self, value: TraceMode) -> None: ...
    @property
    def trace_cutoff(self) -> float:
        """Traces below this are dropped, in (0, 1]."""
    @trace_cutoff.setter
    def trace_cutoff(self, value: _Float) -> None: ...
    @property
    def actions(self) -> list[float]:
        """Joint increments [rad]: non-empty, finite, distinct."""
    @actions.setter
    def actions(self, value: Sequence[_Float]) -> None: ...
    @property
    def episodes(self) -> int:
        """Episodes per target (>= 1)."""
    @episodes.setter
    def episodes(self, value: _Int) -> None: ...
    @property
    def steps(self) -> int:
        """Actions per episode (>= 1)."""
    @steps.setter
    def steps(self, value: _Int) -> None: ...
    @property
    def target_radius(self) -> float:
        """[m] goal radius (> 0)."""
    @target_radius.setter
    def target_radius(self, value: _Float) -> None: ...
    @property
    def reward_quantum(self) -> float:
        """[m] distance per reward level (> 0)."""
    @reward_quantum.setter
    def reward_quantum(self, value: _Float) -> None: ...
    @property
    def reward_guided(self) -> bool:
        """Start episodes from the best pose and halve epsilon on each improvement."""
    @reward_guided.setter
    def reward_guided(self, value: bool) -> None: ...
    @property
    def greedy_after(self) -> int:
        """K: epsilon = 0 after K goal hits (>= 1)."""
    @greedy_after.setter
    def greedy_after(self, value: _Int) -> None: ...
    @property
    def stop_on_convergence(self) -> bool:
        """Stop at the first greedy episode that reaches the goal."""
    @stop_on_convergence.setter
    def stop_on_convergence(self, value: bool) -> None: ...
    @property
    def divergence_limit(self) -> float:
        """|TD error| above this ends the solve as diverged (> 0)."""
    @divergence_limit.setter
    def divergence_limit(self, value: _Float) -> None: ...
    @property
    def attempts(self) -> int:
        """Fresh learners (new seeds) tried in turn until one reaches the goal (>= 1; 1 = the paper)."""
    @attempts.setter
    def attempts(self, value: _Int) -> None: ...
    @property
    def max_seconds(self) -> float:
        """Wall-time budget per solve [s], 0 = none; when it runs out the status is time_limit."""
    @max_seconds.setter
    def max_seconds(self, value: _Float) -> None: ...

# --- results ----------------------------------------------------------------

class SolveResult:
    """What a solve returns."""

    @property
    def status(self) -> Status:
        """Outcome: converged, reached, not_reached, diverged, out_of_reach, time_limit or interrupted."""
    @property
    def q(self) -> _Vector:
        """Best joint values found [rad], shape (n_joints,)."""
    @property
    def position(self) -> _Vector:
        """Tip position at q [m], shape (3,)."""
    @property
    def target(self) -> _Vector:
        """Target [m], shape (3,)."""
    @property
    def error(self) -> float:
        """|position - target| [m]."""
    @property
    def reached(self) -> bool:
        """error <= target_radius."""
    @property
    def episodes(self) -> int:
        """Episodes run (to convergence when converged)."""
    @property
    def actions(self) -> int:
        """Actions taken over all episodes."""
    @property
    def fk_evaluations(self) -> int:
        """Forward kinematics calls made by the solve."""
    @property
    def goal_hits(self) -> int:
        """Episodes that ended in the goal."""
    @property
    def attempts(self) -> int:
        """Attempts made (config.attempts is the most)."""
    @property
    def target_distance(self) -> float:
        """|target - first joint origin| [m]."""
    @property
    def reach(self) -> float:
        """The robot's reach bound [m] (Robot.reach)."""
    @property
    def seconds(self) -> float:
        """Wall time of the solve [s]."""
    @property
    def history(self) -> numpy.typing.NDArray[numpy.void]:
        """Per-episode record array, shape (episodes,), fields accumulated_reward, best_reward, steps, epsilon, reached_goal, attempt."""
    def __repr__(self) -> str:
        """SolveResult(status=..., error=... mm, reached=..., episodes=..., actions=..., q=[...])."""

class TileCoder:
    """Spherical tile coder (read-only view of a solver's)."""

    @property
    def tilings(self) -> int:
        """Number of tilings T."""
    @property
    def dims(self) -> int:
        """State dimensions: 2 (R, phi) for planar arms, else 3 (R, phi, theta)."""
    @property
    def tiles_per_tiling(self) -> int:
        """Tiles in one tiling (product of the tile positions per dimension)."""
    @property
    def n_features(self) -> int:
        """Total features: tilings * tiles_per_tiling."""
    @property
    def offsets(self) -> _Matrix:
        """Offsets in tile widths, shape (T, dims)."""
    @property
    def widths(self) -> _Vector:
        """Tile widths [m, rad, rad], shape (dims,)."""
    @property
    def origin(self) -> _Vector:
        """Centre of the spherical coordinates [m], shape (3,)."""
    @property
    def ranges(self) -> dict[str, float]:
        """The covered box: r_min, r_max [m], theta_min, theta_max [rad]."""
    def spherical(self, p: numpy.typing.ArrayLike) -> _Vector:
        """(R [m], phi [rad] in [0, 2 pi), theta [rad]) of p, shape (3,), about the origin."""
    def active_features(self, p: numpy.typing.ArrayLike) -> list[int]:
        """The T active feature indices of position p [m], shape (3,); tiling k's lies in block k."""

class Solver:
    """Multi-agent Sarsa(lambda) IK solver for one robot and config."""

    def __init__(self, robot: Robot, config: SolverConfig = ...) -> None:
        """Validate config against robot and build the tile coder; config defaults to paper_planar()."""
    def solve(self, target: numpy.typing.ArrayLike, *, seed: _Int = 0) -> SolveResult:
        """Solve for target [m], shape (3,) or (2,) for planar arms. The same seed gives the same result.

        The GIL is released; Ctrl-C stops the solve within 0.5 s and raises KeyboardInterrupt."""
    def solve_many(self, targets: numpy.typing.ArrayLike, *, seed: _Int = 0, threads: _Int = 0) -> list[SolveResult]:
        """Solve each row of targets, shape (N, 3) or (N, 2), with seed + i on threads threads (0: all cores).

        Equal to solving them one by one. Ctrl-C stops every thread and raises KeyboardInterrupt."""
    @property
    def robot(self) -> Robot:
        """The robot the solver was built for."""
    @property
    def config(self) -> SolverConfig:
        """The config the solver was built with."""
    @property
    def tile_coder(self) -> TileCoder:
        """The solver's tile coder."""
    @property
    def learner_bytes(self) -> int:
        """Bytes of learner state (weights, trace slots) one solve allocates."""
    def __repr__(self) -> str:
        """Solver(robot=..., n_agents=..., features=...)."""

# --- building blocks --------------------------------------------------------

class Reward:
    """r = 0 inside target_radius, else -ceil((d - target_radius) / quantum)."""

    def __init__(self, *, target_radius: _Float = 0.008, quantum: _Float = 0.001) -> None:
        """Reward with goal radius [m] and distance per reward level [m]."""
    def __call__(self, distance: _Float) -> float:
        """Reward for a tip at distance [m] from the target."""
    @property
    def target_radius(self) -> float:
        """[m] the goal sphere."""
    @property
    def quantum(self) -> float:
        """[m] distance per reward level."""

# --- environments (marl_ik_cpp.envs builds Gymnasium and PettingZoo envs on these) ---

_StepTuple = tuple[_Vector, float, bool, bool, float]
_BatchTuple = tuple[_Matrix, _Vector, numpy.typing.NDArray[numpy.bool_], numpy.typing.NDArray[numpy.bool_], _Vector]

class ReachTask:
    """One reaching episode on the C++ core: the config's action set, reward and step limit."""

    def __init__(self, robot: Robot, config: SolverConfig | None = None) -> None:
        """config: actions, target_radius, reward_quantum and steps are used; None: SolverConfig.for_robot(robot)."""
    @property
    def robot(self) -> Robot:
        """The robot."""
    @property
    def actions(self) -> list[float]:
        """Joint increments [rad or m] an action index picks."""
    @property
    def n_actions(self) -> int:
        """len(actions)."""
    @property
    def max_increment(self) -> float:
        """Largest |increment| [rad or m]; step_increments clips to +- this."""
    @property
    def reward(self) -> Reward:
        """The solver's reward for this config."""
    @property
    def max_steps(self) -> int:
        """Steps per episode before truncation."""
    @property
    def observation_size(self) -> int:
        """6 + n_joints."""
    @property
    def position_bound(self) -> float:
        """Half-width [m] of the box about robot.origin for tip and target: 2 x reach."""
    @property
    def observation_low(self) -> _Vector:
        """Lower bounds of the observation."""
    @property
    def observation_high(self) -> _Vector:
        """Upper bounds of the observation."""
    def check_target(self, target: numpy.typing.ArrayLike, name: str = "target") -> _Vector:
        """The target as shape (3,) [m]; ValueError naming `name` for a bad one."""
    def reset(self, target: numpy.typing.ArrayLike, q: numpy.typing.ArrayLike | None = None) -> _Vector:
        """Starts an episode at q (None: the rest pose); returns the observation."""
    def step(self, actions: numpy.typing.ArrayLike) -> _StepTuple:
        """One step with one action index per unlocked joint: (observation, reward, terminated, truncated, distance)."""
    def step_increments(self, increments: numpy.typing.ArrayLike) -> _StepTuple:
        """One step with increments [rad or m], clipped to +- max_increment."""
    def observation(self) -> _Vector:
        """[tip (3) [m], target (3) [m], q (n_joints) [rad or m]]."""
    @property
    def q(self) -> _Vector:
        """Joint values [rad or m], shape (n_joints,)."""
    @property
    def tip(self) -> _Vector:
        """Tip [m], shape (3,)."""
    @property
    def target(self) -> _Vector:
        """Target [m], shape (3,)."""
    @property
    def distance(self) -> float:
        """|tip - target| [m]."""
    @property
    def steps(self) -> int:
        """Steps taken in this episode."""
    @property
    def started(self) -> bool:
        """reset() has been called."""
    @property
    def done(self) -> bool:
        """The episode terminated or was truncated."""
    def __repr__(self) -> str:
        """ReachTask(robot=..., n_active=..., n_actions=..., max_steps=...)."""

class ReachBatch:
    """n_tasks ReachTasks stepped in one call, on one or more threads."""

    def __init__(self, robot: Robot, n_tasks: _Int, config: SolverConfig | None = None) -> None:
        """n_tasks >= 1 tasks on one robot and config (None: SolverConfig.for_robot(robot))."""
    def __len__(self) -> int:
        """n_tasks."""
    @property
    def size(self) -> int:
        """n_tasks."""
    def task(self, i: _Int) -> ReachTask:
        """Task i (read-only view)."""
    def reset(self, i: _Int, target: numpy.typing.ArrayLike, q: numpy.typing.ArrayLike | None = None) -> _Vector:
        """Starts task i's episode; returns its observation."""
    def step(
        self, actions: numpy.typing.ArrayLike, *, active: numpy.typing.ArrayLike | None = None, threads: _Int = 1
    ) -> _BatchTuple:
        """Steps the tasks with active[i] (None: all) by the rows of actions, shape (N, n_active)."""
    def step_increments(
        self, increments: numpy.typing.ArrayLike, *, active: numpy.typing.ArrayLike | None = None, threads: _Int = 1
    ) -> _BatchTuple:
        """step with increments [rad or m], shape (N, n_active)."""
    def observations(self) -> _Matrix:
        """Every task's observation, shape (N, 6 + n_joints)."""
    def __repr__(self) -> str:
        """ReachBatch(robot=..., n_tasks=...)."""

def status_name(status: Status) -> str:
    """Name of a status: converged, reached, not_reached or diverged."""
