"""The reaching task as standard reinforcement-learning environments, on the C++ core.

- :class:`ReachEnv`: a Gymnasium ``Env``; one action per unlocked joint.
- :class:`ReachVectorEnv`: a Gymnasium ``VectorEnv`` of N such environments, stepped
  in one C++ call (:class:`marl_ik_cpp.ReachBatch`), next-step autoreset.
- :class:`MultiJointReachEnv`: a PettingZoo ``ParallelEnv`` with one agent per unlocked
  joint (named after it) and the one global reward for all: the paper's setting.

Every step is one call into :class:`marl_ik_cpp.ReachTask`: one increment per unlocked
joint from the config's action set (``SolverConfig.actions``), clamped to the joint
limits, then one FK; the reward is the solver's
(``Reward(target_radius=config.target_radius, quantum=config.reward_quantum)`` of the
distance), ``terminated`` means the tip is inside ``config.target_radius`` and
``truncated`` that ``config.steps`` steps were taken. A step is the step of
``Solver.solve``: the same actions from the same pose give the same tips and rewards.

The observation, float64, of size ``6 + robot.n_joints``::

    [tip x, y, z [m], target x, y, z [m], q_0 .. q_{n_joints-1} [rad or m]]

in a ``Box`` whose position bounds are ``robot.origin +- 2 * robot.reach`` and whose
joint bounds are the limits (locked joints included, at their rest value). Planar arms
have z = 0. ``reset(seed=..., options={"target": ..., "q": ...})`` starts at ``q``
(default: the rest pose) with ``target`` (default: one of ``targets`` picked at random,
or, without ``targets``, the tip of joint values drawn uniformly within the limits, as
``marl_ik_cpp.targets.random_reachable`` draws them). Other option keys are ignored.
The random draws come from the seeded generator of ``reset(seed=...)``, so a seed
gives the same targets and, with the same actions, the same episode. See docs/envs.md.

Pose targets (``ReachEnv(robot, poses=True)``, and ``MultiJointReachEnv``): the targets are
4 x 4 frames (default: the tip frame of joint values drawn uniformly within the limits), the
observation, of size ``9 + robot.n_joints``, is::

    [tip x, y, z [m], target x, y, z [m], orientation error (3) [m], q_0 .. q_{n_joints-1}]

the orientation error being ``config.orientation_scale`` times the rotation vector from the
tip's orientation to the target's (base frame; bounded by +- pi x orientation_scale), and a
step ends in the goal when the tip is within ``config.target_radius`` and its orientation
within ``config.orientation_tolerance``; the reward is that of the solver's learners on a
pose (0 in the goal, else at most -1, falling with the 6-D error). ``info`` adds
``"angle_error"`` [rad]. The arm must give its tip frame (``robot.has_orientation``).

Needs the ``envs`` extra: ``pip install 'marl_ik_cpp[envs]'`` (gymnasium, pettingzoo).
"""

from __future__ import annotations

from typing import Any, Optional, Sequence, Union

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
    from gymnasium.utils import seeding
    from gymnasium.vector import AutoresetMode, VectorEnv
    from gymnasium.vector.utils import batch_space
    from pettingzoo import ParallelEnv
except ImportError as error:  # pragma: no cover - exercised only without the extra
    raise ImportError(
        "marl_ik_cpp.envs needs the envs extra: pip install 'marl_ik_cpp[envs]' (gymnasium, pettingzoo)"
    ) from error

from ._core import ReachBatch, ReachTask, Robot, SolverConfig, check_pose

__all__ = ["ENV_ID", "ACTION_MODES", "MultiJointReachEnv", "ReachEnv", "ReachVectorEnv"]

#: The Gymnasium id: ``gymnasium.make(ENV_ID, robot=...)``, ``gymnasium.make_vec(ENV_ID, num_envs=8, robot=...)``.
ENV_ID = "marl_ik_cpp/Reach-v0"
#: ``action="discrete"``: one index into ``config.actions`` per joint; ``"continuous"``: increments [rad or m].
ACTION_MODES = ("discrete", "continuous")


def _robot(robot: Union[Robot, str, dict]) -> Robot:
    """A Robot, or the robot of a spec string or dict (marl_ik_cpp.specs.robot_spec)."""
    if isinstance(robot, Robot):
        return robot
    if isinstance(robot, (str, dict)):
        from .specs import robot_from_spec, robot_spec

        return robot_from_spec(robot_spec(robot))
    raise TypeError(f"robot must be a Robot, a robot spec string ('planar', 'baxter', 'continuum:3x40', a URDF "
                    f"path) or a spec dict, got {type(robot).__name__}")


def _config(robot: Robot, config: Optional[SolverConfig], max_steps: Optional[int]) -> SolverConfig:
    """A copy of config (None: SolverConfig.for_robot(robot)) with steps = max_steps if given."""
    c = SolverConfig.for_robot(robot) if config is None else config.replace()
    if max_steps is not None:
        c.steps = max_steps  # ValueError "steps must be >= 1, got ..." from the core
    return c


def _check_action_mode(action: str) -> None:
    if action not in ACTION_MODES:
        raise ValueError(f"action must be one of {ACTION_MODES}, got {action!r}")


def _check_render_mode(render_mode: Optional[str]) -> None:
    if render_mode is not None:
        raise ValueError(f"render_mode must be None (these environments draw nothing), got {render_mode!r}")


def _observation_space(task: ReachTask) -> spaces.Box:
    return spaces.Box(task.observation_low, task.observation_high, dtype=np.float64)


def _action_space(task: ReachTask, action: str, n_joints: Optional[int] = None) -> spaces.Space:
    """The action space of n_joints joints (MultiDiscrete, or a Box of increments), or, for
    n_joints None, of one agent's joint (Discrete, or a Box of shape (1,))."""
    if action == "discrete":
        if n_joints is None:
            return spaces.Discrete(task.n_actions)
        return spaces.MultiDiscrete(np.full(n_joints, task.n_actions))
    shape = (1 if n_joints is None else n_joints,)
    return spaces.Box(-task.max_increment, task.max_increment, shape=shape, dtype=np.float64)


class _Targets:
    """Where reset finds its target and start pose (see the module docstring)."""

    def __init__(self, task: ReachTask, targets: Any) -> None:
        self.robot = task.robot
        self.poses = task.poses
        self.check = self._check_pose if task.poses else task.check_target
        self._check_position = task.check_target
        self.targets: Optional[np.ndarray] = None
        if targets is not None:
            rows = np.asarray(targets, dtype=float)
            if self.poses and (rows.ndim != 3 or rows.shape[0] == 0):
                raise ValueError(f"targets must have shape (N, 4, 4) (poses) with N >= 1, got {rows.shape}")
            if not self.poses and rows.ndim == 3:
                raise ValueError(f"targets of shape {rows.shape} are poses: pass poses=True for pose targets")
            if not self.poses and (rows.ndim != 2 or rows.shape[0] == 0):
                raise ValueError(f"targets must have shape (N, 3), or (N, 2) for a planar arm, with N >= 1, "
                                 f"got {rows.shape}")
            self.targets = np.array([self.check(row, f"targets[{i}]") for i, row in enumerate(rows)])
        self.lower, self.upper, self.rest = self.robot.lower, self.robot.upper, self.robot.rest
        self.locked = np.asarray(self.robot.locked, dtype=bool)

    def pick(self, rng: np.random.Generator, options: Optional[dict]) -> tuple[np.ndarray, Optional[np.ndarray]]:
        """(target [m], start pose or None for the rest pose) for one reset."""
        options = options or {}
        if options.get("target") is not None:
            target = self.check(options["target"], 'options["target"]')
        elif self.targets is not None:
            target = self.targets[rng.integers(len(self.targets))]
        else:
            q = rng.uniform(self.lower, self.upper)
            q[self.locked] = self.rest[self.locked]
            target = self.robot.fk_pose(q) if self.poses else self.robot.fk(q)
        return target, options.get("q")

    def _check_pose(self, target: Any, name: str) -> np.ndarray:
        """A pose target, shape (4, 4), checked (check_pose) with its position inside the observation box."""
        pose = check_pose(target, name=name)
        self._check_position(pose[:3, 3], f"{name} position")
        return pose


class _OneTask:
    """What ReachEnv and MultiJointReachEnv share: one ReachTask and where its resets start."""

    def _setup(self, robot: Any, config: Optional[SolverConfig], targets: Any, action: str,
               max_steps: Optional[int], render_mode: Optional[str], poses: bool = False) -> None:
        _check_action_mode(action)
        _check_render_mode(render_mode)
        self.robot = _robot(robot)
        self.config = _config(self.robot, config, max_steps)
        self.poses = bool(poses)
        self.task = ReachTask(self.robot, self.config, poses=self.poses)
        self.action_mode = action
        self.render_mode = render_mode
        self._step = self.task.step if action == "discrete" else self.task.step_increments
        self._targets = _Targets(self.task, targets)

    def _info(self, distance: float) -> dict:
        """{"distance": [m]}, and for pose targets "angle_error" [rad]."""
        if self.poses:
            return {"distance": distance, "angle_error": self.task.angle}
        return {"distance": distance}


class ReachEnv(_OneTask, gymnasium.Env):
    """Reach a target with one increment per unlocked joint per step (a Gymnasium ``Env``).

    robot: any :class:`marl_ik_cpp.Robot` (KDL chain, planar, continuum, ``from_function``), or
    a robot spec (``"planar"``, ``"baxter"``, ``"continuum:3x40"``, a dict of
    ``marl_ik_cpp.specs.robot_spec``).
    config: the solver config whose ``actions``, ``target_radius``, ``reward_quantum`` and
    ``steps`` (the step limit) define the task; None: ``SolverConfig.for_robot(robot)``.
    targets: shape (N, 3) (or (N, 2) planar) [m] to draw reset targets from (poses: shape
    (N, 4, 4)); None: random reachable targets. action: ``"discrete"`` (``MultiDiscrete``: one
    index into ``config.actions`` per unlocked joint) or ``"continuous"`` (``Box`` of
    increments [rad or m], clipped to +- the largest action). max_steps: overrides
    ``config.steps``. poses: pose targets (the module docstring); ``config``'s
    ``orientation_tolerance`` and ``orientation_scale`` then count too.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        robot: Robot,
        config: Optional[SolverConfig] = None,
        targets: Any = None,
        *,
        action: str = "discrete",
        max_steps: Optional[int] = None,
        render_mode: Optional[str] = None,
        poses: bool = False,
    ) -> None:
        self._setup(robot, config, targets, action, max_steps, render_mode, poses)
        self.observation_space = _observation_space(self.task)
        self.action_space = _action_space(self.task, action, self.robot.n_active)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None) -> tuple[np.ndarray, dict]:
        """Starts an episode; returns (observation, {"distance": |tip - target| [m]}) (poses: and
        "angle_error" [rad])."""
        super().reset(seed=seed)
        target, q = self._targets.pick(self.np_random, options)
        observation = self.task.reset(target, q)
        return observation, self._info(self.task.distance)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        """One step; returns (observation, reward, terminated, truncated, {"distance": [m]}) (poses: and
        "angle_error" [rad])."""
        observation, reward, terminated, truncated, distance = self._step(action)
        return observation, reward, terminated, truncated, self._info(distance)


class ReachVectorEnv(VectorEnv):
    """``num_envs`` :class:`ReachEnv` s stepped together in one C++ call (a Gymnasium ``VectorEnv``).

    Equal, step for step, to ``gymnasium.vector.SyncVectorEnv`` over ReachEnvs with the
    same arguments: ``reset(seed=s)`` seeds environment i with ``s + i``, and an
    environment whose episode ended is reset by the next ``step`` (its action ignored,
    reward 0: ``AutoresetMode.NEXT_STEP``). ``options`` of ``reset`` apply to every
    environment, with ``"reset_mask"`` (bool, shape (num_envs,)) to reset only some.
    threads: threads of the C++ step (0: all cores; a ``from_function`` arm uses 1).
    The other arguments are ReachEnv's.
    """

    metadata: dict[str, Any] = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        robot: Robot,
        num_envs: int = 1,
        config: Optional[SolverConfig] = None,
        targets: Any = None,
        *,
        action: str = "discrete",
        max_steps: Optional[int] = None,
        threads: int = 1,
        render_mode: Optional[str] = None,
    ) -> None:
        _check_action_mode(action)
        _check_render_mode(render_mode)
        if num_envs < 1:
            raise ValueError(f"num_envs must be >= 1, got {num_envs}")
        if threads < 0:
            raise ValueError(f"threads must be >= 0, got {threads}")
        self.robot = robot = _robot(robot)
        self.config = _config(robot, config, max_steps)
        self.batch = ReachBatch(robot, num_envs, self.config)
        self.num_envs = num_envs
        self.threads = threads
        self.action_mode = action
        self.render_mode = render_mode
        task = self.batch.task(0)
        self.single_observation_space = _observation_space(task)
        self.single_action_space = _action_space(task, action, robot.n_active)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._step = self.batch.step if action == "discrete" else self.batch.step_increments
        self._targets = _Targets(task, targets)
        self._rngs: list[Optional[np.random.Generator]] = [None] * num_envs
        self._autoreset = np.zeros(num_envs, dtype=bool)
        self._all = np.ones(num_envs, dtype=bool)

    def _reset_one(self, i: int, options: Optional[dict]) -> None:
        rng = self._rngs[i]
        assert rng is not None
        target, q = self._targets.pick(rng, options)
        self.batch.reset(i, target, q)

    def reset(
        self, *, seed: Union[int, Sequence[Optional[int]], None] = None, options: Optional[dict] = None
    ) -> tuple[np.ndarray, dict]:
        """Resets every environment (or those of options["reset_mask"]); returns (observations, infos)."""
        if seed is None:
            seeds: Sequence[Optional[int]] = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed must be an int or a list of num_envs = {self.num_envs} seeds, got "
                                 f"{len(seeds)} seeds")
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is None:
            mask = self._all
        else:
            mask = np.asarray(mask)
            if mask.dtype != np.bool_ or mask.shape != (self.num_envs,):
                raise ValueError(f'options["reset_mask"] must be a bool array of shape ({self.num_envs},), got '
                                 f"dtype {mask.dtype} and shape {mask.shape}")
        for i in np.flatnonzero(mask):
            if seeds[i] is not None or self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(seeds[i])
            self._reset_one(int(i), options)
        self._autoreset[mask] = False
        observations = self.batch.observations()
        return observations, self._infos(np.array([self.batch.task(i).distance for i in range(self.num_envs)]))

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        """Steps every environment (resetting those whose episode ended last step) in one C++ call."""
        active = None
        if self._autoreset.any():
            for i in np.flatnonzero(self._autoreset):
                self._reset_one(int(i), None)
            active = ~self._autoreset
        observations, rewards, terminated, truncated, distances = self._step(
            actions, active=active, threads=self.threads)
        self._autoreset = terminated | truncated
        return observations, rewards, terminated, truncated, self._infos(distances)

    def _infos(self, distances: np.ndarray) -> dict:
        return {"distance": distances, "_distance": self._all.copy()}


class MultiJointReachEnv(_OneTask, ParallelEnv):
    """One agent per unlocked joint, one global reward (a PettingZoo ``ParallelEnv``).

    Agents are named after their joints (``possible_agents`` = the unlocked joints'
    names, in chain order). Every agent observes the whole observation of the module
    docstring (tip, target, all joint values; ``state()`` is the same vector) and gets
    the same reward, terminated and truncated flags: the paper's independent learners
    share the tip position and the reward. Each agent's action is one index into
    ``config.actions`` (``Discrete``) or, with ``action="continuous"``, its increment
    [rad or m] (``Box`` of shape (1,)). Every live agent acts in every step; when the
    episode ends all agents leave together. The arguments are ReachEnv's (``poses=True``:
    pose targets, as there).
    """

    metadata: dict[str, Any] = {"name": "marl_ik_reach_v0", "render_modes": [], "is_parallelizable": True}

    def __init__(
        self,
        robot: Robot,
        config: Optional[SolverConfig] = None,
        targets: Any = None,
        *,
        action: str = "discrete",
        max_steps: Optional[int] = None,
        render_mode: Optional[str] = None,
        poses: bool = False,
    ) -> None:
        self._setup(robot, config, targets, action, max_steps, render_mode, poses)
        names = self.robot.joint_names
        self.possible_agents = [names[j] for j in self.robot.active_joints]
        self.agents: list[str] = []
        self._order = {agent: i for i, agent in enumerate(self.possible_agents)}
        self.state_space = _observation_space(self.task)
        self._observation_spaces = {agent: self.state_space for agent in self.possible_agents}
        self._action_spaces = {agent: _action_space(self.task, action) for agent in self.possible_agents}
        self._rng: Optional[np.random.Generator] = None

    def observation_space(self, agent: str) -> spaces.Space:
        """The observation space of `agent` (the same Box for every agent)."""
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        """The action space of `agent`: Discrete(len(config.actions)) or a Box of shape (1,)."""
        return self._action_spaces[agent]

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None) -> tuple[dict, dict]:
        """Starts an episode; returns (observations, infos) keyed by agent."""
        if seed is not None or self._rng is None:
            self._rng, _ = seeding.np_random(seed)
        target, q = self._targets.pick(self._rng, options)
        observation = self.task.reset(target, q)
        self.agents = list(self.possible_agents)
        return self._per_agent(observation), {agent: self._info(self.task.distance) for agent in self.agents}

    def step(self, actions: dict) -> tuple[dict, dict, dict, dict, dict]:
        """One step of every agent; returns (observations, rewards, terminations, truncations, infos)."""
        if not self.agents:
            raise RuntimeError("step after the episode ended (no agents left); reset first")
        unknown = set(actions) - set(self._order)
        if unknown:
            raise ValueError(f"actions has entries for {sorted(unknown)}, which are not agents of this environment "
                             f"(agents: {self.possible_agents})")
        values = []
        for agent in self.possible_agents:
            if agent not in actions:
                raise ValueError(f"actions has no action for agent {agent!r}: every agent acts in every step")
            values.append(actions[agent])
        joint_actions = np.asarray(values)  # integer or float dtype as given: the core rejects float indices
        n = len(values)
        if joint_actions.shape not in ((n,), (n, 1)):
            raise ValueError(f"each agent's action must be one value, got actions of shape {joint_actions.shape[1:]}")
        joint_actions = joint_actions.reshape(n)
        observation, reward, terminated, truncated, distance = self._step(joint_actions)
        agents = self.agents
        result = (
            self._per_agent(observation),
            dict.fromkeys(agents, reward),
            dict.fromkeys(agents, terminated),
            dict.fromkeys(agents, truncated),
            {agent: self._info(distance) for agent in agents},
        )
        if terminated or truncated:
            self.agents = []
        return result

    def state(self) -> np.ndarray:
        """The global state: the observation every agent sees."""
        return self.task.observation()

    def _per_agent(self, observation: np.ndarray) -> dict:
        # A copy each, so that an agent's consumer cannot change another agent's observation.
        return {agent: observation.copy() for agent in self.agents}

    def render(self) -> None:
        """These environments draw nothing (render_mode is None)."""
        return None

    def close(self) -> None:
        """Nothing to release."""


if ENV_ID not in gymnasium.registry:
    gymnasium.register(ENV_ID, entry_point="marl_ik_cpp.envs:ReachEnv",
                       vector_entry_point="marl_ik_cpp.envs:ReachVectorEnv")
