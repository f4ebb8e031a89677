"""The Gymnasium and PettingZoo environments of marl_ik_cpp.envs and the C++ step behind
them (ReachTask, ReachBatch): the libraries' own API checks on three arms, seeds,
the solver's reward, vectorised stepping, a Python-function arm and the input checks.
Skipped without the envs extra (pip install 'marl_ik_cpp[envs]')."""

from __future__ import annotations

import numpy as np
import pytest

import marl_ik_cpp as mik

gymnasium = pytest.importorskip("gymnasium", reason="needs the envs extra: pip install 'marl_ik_cpp[envs]'")
pytest.importorskip("pettingzoo", reason="needs the envs extra: pip install 'marl_ik_cpp[envs]'")

from gymnasium.utils.env_checker import check_env  # noqa: E402
from pettingzoo.test import parallel_api_test, parallel_seed_test  # noqa: E402

from marl_ik_cpp import envs  # noqa: E402

#: Robot specs of the planar arm, the Baxter and a continuum arm.
ARMS = {"planar": "planar", "baxter": "baxter", "continuum_3x40": "continuum:3x40"}
MODES = envs.ACTION_MODES


def robot_of(arm: str) -> mik.Robot:
    return envs._robot(ARMS[arm])


def run_episode(env, seed: int, steps: int, options=None):
    """Observations and rewards of `steps` seeded random actions (or until the episode ends)."""
    obs, _ = env.reset(seed=seed, options=options)
    env.action_space.seed(seed)
    out = [obs]
    rewards = []
    for _ in range(steps):
        obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
        out.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            break
    return np.array(out), np.array(rewards)


# --- the libraries' API checks ----------------------------------------------------------


@pytest.mark.parametrize("action", MODES)
@pytest.mark.parametrize("arm", ARMS)
def test_gymnasium_check_env_passes(arm: str, action: str) -> None:
    env = gymnasium.make(envs.ENV_ID, robot=ARMS[arm], action=action)
    check_env(env.unwrapped)  # with the render and close checks: the spec re-makes the env


def test_gymnasium_make_takes_a_robot_too(baxter_robot: mik.Robot) -> None:
    env = gymnasium.make(envs.ENV_ID, robot=baxter_robot, targets=[[0.6, 0.5, 0.2]])
    check_env(env.unwrapped)  # the spec copies the robot
    assert env.unwrapped.robot.fingerprint == baxter_robot.fingerprint


@pytest.mark.parametrize("action", MODES)
@pytest.mark.parametrize("arm", ARMS)
def test_pettingzoo_parallel_api_test_passes(arm: str, action: str) -> None:
    robot = robot_of(arm)
    parallel_api_test(envs.MultiJointReachEnv(robot, action=action, max_steps=40), num_cycles=100)
    parallel_seed_test(lambda: envs.MultiJointReachEnv(robot, action=action, max_steps=40), num_cycles=100)


def test_make_vec_builds_the_batched_env() -> None:
    vec = gymnasium.make_vec(envs.ENV_ID, num_envs=3, robot="planar")
    assert isinstance(vec.unwrapped, envs.ReachVectorEnv)
    obs, infos = vec.reset(seed=0)
    assert obs.shape == (3, 12)
    assert infos["distance"].shape == (3,)
    vec.close()


# --- spaces and layout --------------------------------------------------------------------


def test_observation_is_tip_target_and_joints_in_a_bounded_box(baxter_robot: mik.Robot) -> None:
    env = envs.ReachEnv(baxter_robot)
    obs, info = env.reset(seed=3)
    assert obs.shape == (6 + 7,) and obs.dtype == np.float64
    np.testing.assert_array_equal(obs[:3], baxter_robot.fk(baxter_robot.rest))
    np.testing.assert_array_equal(obs[6:], baxter_robot.rest)
    np.testing.assert_array_max_ulp(info["distance"], np.linalg.norm(obs[:3] - obs[3:6]), maxulp=2)
    space = env.observation_space
    np.testing.assert_array_equal(space.low[:3], baxter_robot.origin - 2 * baxter_robot.reach)
    np.testing.assert_array_equal(space.high[3:6], baxter_robot.origin + 2 * baxter_robot.reach)
    np.testing.assert_array_equal(space.low[6:], baxter_robot.lower)
    np.testing.assert_array_equal(space.high[6:], baxter_robot.upper)


def test_action_spaces_come_from_the_config(baxter_robot: mik.Robot) -> None:
    config = mik.SolverConfig.paper_baxter()
    discrete = envs.ReachEnv(baxter_robot, config)
    assert isinstance(discrete.action_space, gymnasium.spaces.MultiDiscrete)
    np.testing.assert_array_equal(discrete.action_space.nvec, [len(config.actions)] * 6)  # left_w2 locked
    continuous = envs.ReachEnv(baxter_robot, config, action="continuous")
    assert continuous.action_space.shape == (6,)
    assert continuous.action_space.high[0] == max(abs(a) for a in config.actions)
    assert envs.ReachEnv(baxter_robot).config.to_dict() == mik.SolverConfig.for_robot(baxter_robot).to_dict()


def test_agents_are_the_unlocked_joints(baxter_robot: mik.Robot) -> None:
    env = envs.MultiJointReachEnv(baxter_robot)
    assert env.possible_agents == [n for n, locked in zip(baxter_robot.joint_names, baxter_robot.locked)
                                   if not locked]
    assert "left_w2" not in env.possible_agents
    agent = env.possible_agents[0]
    assert env.action_space(agent) == gymnasium.spaces.Discrete(len(env.config.actions))
    assert env.observation_space(agent) == env.state_space


# --- seeds, targets and start poses ----------------------------------------------------------


@pytest.mark.parametrize("arm", ["planar", "baxter"])
def test_the_same_seed_gives_the_same_episode(arm: str) -> None:
    env = envs.ReachEnv(robot_of(arm))
    obs_a, rewards_a = run_episode(env, seed=11, steps=60)
    obs_b, rewards_b = run_episode(envs.ReachEnv(robot_of(arm)), seed=11, steps=60)
    np.testing.assert_array_equal(obs_a, obs_b)
    np.testing.assert_array_equal(rewards_a, rewards_b)
    other, _ = run_episode(env, seed=12, steps=60)
    assert not np.array_equal(other[0, 3:6], obs_a[0, 3:6])  # another target


def test_reset_draws_random_reachable_targets_from_its_seed(planar_robot: mik.Robot,
                                                            baxter_robot: mik.Robot) -> None:
    for robot in (planar_robot, baxter_robot):
        obs, _ = envs.ReachEnv(robot).reset(seed=5)
        np.testing.assert_array_equal(obs[3:6], mik.targets.random_reachable(robot, 1, seed=5)[0])


def test_reset_picks_from_the_given_targets(planar_robot: mik.Robot) -> None:
    targets = np.array([[0.5, 0.3], [-0.2, 0.6], [0.1, -0.7]])  # (x, y) rows on a planar arm
    env = envs.ReachEnv(planar_robot, targets=targets)
    seen = {tuple(env.reset(seed=s)[0][3:5]) for s in range(20)}
    assert seen == {tuple(t) for t in targets}


def test_reset_options_give_the_target_and_the_start_pose(baxter_robot: mik.Robot) -> None:
    q = baxter_robot.rest.copy()
    q[:3] = [0.2, -0.3, 0.4]
    obs, _ = envs.ReachEnv(baxter_robot).reset(options={"target": [0.6, 0.5, 0.2], "q": q})
    np.testing.assert_array_equal(obs[3:6], [0.6, 0.5, 0.2])
    np.testing.assert_array_equal(obs[6:], q)
    np.testing.assert_array_equal(obs[:3], baxter_robot.fk(q))


def test_unknown_reset_options_are_ignored(planar_robot: mik.Robot) -> None:
    # PettingZoo's API test resets with options={"options": 1}: only "target" and "q" are read.
    a, _ = envs.ReachEnv(planar_robot).reset(seed=2, options={"options": 1})
    b, _ = envs.ReachEnv(planar_robot).reset(seed=2)
    np.testing.assert_array_equal(a, b)


# --- the solver's step and reward ----------------------------------------------------------------


@pytest.mark.parametrize("action", MODES)
@pytest.mark.parametrize("arm", ["planar", "baxter", "continuum_3x40"])
def test_rewards_equal_the_solvers_reward_for_the_same_poses(arm: str, action: str) -> None:
    robot = robot_of(arm)
    env = envs.ReachEnv(robot, action=action)
    reward = mik.Reward(target_radius=env.config.target_radius, quantum=env.config.reward_quantum)
    obs, _ = env.reset(seed=4)
    env.action_space.seed(4)
    for _ in range(30):
        obs, r, terminated, truncated, info = env.step(env.action_space.sample())
        tip = robot.fk(obs[6:])  # the pose the observation reports
        np.testing.assert_array_equal(obs[:3], tip)
        # numpy's norm and Eigen's (the solver's) may round the last bit differently
        np.testing.assert_array_max_ulp(info["distance"], np.linalg.norm(tip - obs[3:6]), maxulp=2)
        assert r == reward(info["distance"])
        assert terminated == (info["distance"] <= env.config.target_radius)


def test_a_step_adds_the_chosen_increments_clamped_to_the_limits(planar_robot: mik.Robot) -> None:
    robot = planar_robot.with_limits(np.full(6, -0.1), np.full(6, 0.1))
    env = envs.ReachEnv(robot)
    env.reset(options={"target": [0.9, 0.1], "q": np.full(6, 0.05)})
    actions = env.config.actions
    obs, *_ = env.step(np.array([6, 6, 0, 3, 4, 2]))  # +0.087, +0.087, -0.087, 0, +0.0175, -0.0175
    np.testing.assert_array_equal(obs[6:], np.clip(0.05 + np.array(actions)[[6, 6, 0, 3, 4, 2]], -0.1, 0.1))


def test_terminated_in_the_goal_and_truncated_at_the_step_limit(planar_robot: mik.Robot) -> None:
    env = envs.ReachEnv(planar_robot, max_steps=3)
    one_step_away = planar_robot.rest + env.config.actions[5]
    env.reset(options={"target": planar_robot.fk(one_step_away)})
    _, r, terminated, truncated, _ = env.step(np.full(6, 5))
    assert (r, terminated, truncated) == (0.0, True, False)
    env.reset(seed=0)
    flags = [env.step(np.full(6, 3))[2:4] for _ in range(3)]
    assert flags == [(False, False), (False, False), (False, True)]
    with pytest.raises(RuntimeError, match=r"step after the episode was truncated \(3 steps\); reset first"):
        env.step(np.full(6, 3))


def test_multi_joint_env_gives_every_agent_the_reward_of_the_single_env(baxter_robot: mik.Robot) -> None:
    single = envs.ReachEnv(baxter_robot)
    multi = envs.MultiJointReachEnv(baxter_robot)
    obs, _ = single.reset(seed=9)
    observations, infos = multi.reset(seed=9)
    assert set(observations) == set(multi.possible_agents)
    np.testing.assert_array_equal(observations["left_s0"], obs)
    single.action_space.seed(9)
    for _ in range(20):
        a = single.action_space.sample()
        obs, r, terminated, truncated, _ = single.step(a)
        observations, rewards, terms, truncs, _ = multi.step(dict(zip(multi.possible_agents, a)))
        for agent in multi.possible_agents:
            np.testing.assert_array_equal(observations[agent], obs)
            assert rewards[agent] == r
            assert terms[agent] == terminated and truncs[agent] == truncated
    np.testing.assert_array_equal(multi.state(), obs)


def test_multi_joint_env_removes_every_agent_when_the_episode_ends(planar_robot: mik.Robot) -> None:
    env = envs.MultiJointReachEnv(planar_robot, max_steps=2)
    env.reset(seed=0)
    hold = dict.fromkeys(env.possible_agents, 3)
    env.step(hold)
    assert env.agents == env.possible_agents
    _, _, _, truncations, _ = env.step(hold)
    assert all(truncations.values()) and env.agents == []
    with pytest.raises(RuntimeError, match=r"^step after the episode ended \(no agents left\); reset first$"):
        env.step(hold)


# --- the batched environment ---------------------------------------------------------------------


@pytest.mark.parametrize("action", MODES)
def test_vector_env_equals_sync_vector_env_of_single_envs(baxter_robot: mik.Robot, action: str) -> None:
    # max_steps = 15: several autoresets within the 40 steps compared.
    batched = envs.ReachVectorEnv(baxter_robot, 4, action=action, max_steps=15, threads=2)
    sync = gymnasium.vector.SyncVectorEnv(
        [lambda: envs.ReachEnv(baxter_robot, action=action, max_steps=15) for _ in range(4)])
    obs_b, info_b = batched.reset(seed=21)
    obs_s, info_s = sync.reset(seed=21)
    np.testing.assert_array_equal(obs_b, obs_s)
    np.testing.assert_array_equal(info_b["distance"], info_s["distance"])
    batched.action_space.seed(1)
    for _ in range(40):
        a = batched.action_space.sample()
        step_b = batched.step(a)
        step_s = sync.step(a)
        for got, expected in zip(step_b[:4], step_s[:4]):
            np.testing.assert_array_equal(got, expected)
        np.testing.assert_array_equal(step_b[4]["distance"], step_s[4]["distance"])
    sync.close()


def test_vector_env_reset_mask_resets_only_those_envs(planar_robot: mik.Robot) -> None:
    env = envs.ReachVectorEnv(planar_robot, 3)
    first, _ = env.reset(seed=0)
    env.step(np.full((3, 6), 6))
    stepped = env.batch.observations()
    again, _ = env.reset(seed=5, options={"reset_mask": np.array([False, True, False])})
    np.testing.assert_array_equal(again[[0, 2]], stepped[[0, 2]])
    assert not np.array_equal(again[1, 3:6], first[1, 3:6])  # env 1 has a new target (seed 5 + 1)


def test_batch_results_do_not_depend_on_the_threads(baxter_robot: mik.Robot) -> None:
    one, two = mik.ReachBatch(baxter_robot, 6), mik.ReachBatch(baxter_robot, 6)
    for batch in (one, two):
        for i, t in enumerate(mik.targets.random_reachable(baxter_robot, 6, seed=1)):
            batch.reset(i, t)
    rng = np.random.default_rng(0)
    for _ in range(10):
        a = rng.integers(0, 9, size=(6, 6))
        for got, expected in zip(one.step(a, threads=1), two.step(a, threads=2)):
            np.testing.assert_array_equal(got, expected)


# --- any arm: a Python function ------------------------------------------------------------------


def test_a_function_arm_gives_the_episode_of_the_arm_it_wraps(planar_robot: mik.Robot) -> None:
    def planar_fk(q: np.ndarray) -> np.ndarray:
        return planar_robot.fk(q)[:2]

    arm = mik.Robot.from_function(planar_fk, planar_robot.lower, planar_robot.upper, dims=2,
                                  origin=planar_robot.origin, reach=planar_robot.reach)
    config = mik.SolverConfig.paper_planar()
    check_env(envs.ReachEnv(arm, config), skip_render_check=True)  # built directly: no spec to re-make it from
    parallel_api_test(envs.MultiJointReachEnv(arm, config, max_steps=30), num_cycles=60)
    a = run_episode(envs.ReachEnv(arm, config), seed=3, steps=50)
    b = run_episode(envs.ReachEnv(planar_robot, config), seed=3, steps=50)
    for got, expected in zip(a, b):
        np.testing.assert_array_equal(got, expected)
    vec = envs.ReachVectorEnv(arm, 2, config, threads=2)  # one thread for a function arm
    vec.reset(seed=0)
    assert vec.step(np.zeros((2, 6), dtype=np.int64))[0].shape == (2, 12)


def test_a_failing_function_arm_raises_its_own_error(planar_robot: mik.Robot) -> None:
    calls = []

    def fragile_fk(q: np.ndarray) -> np.ndarray:
        calls.append(1)
        if len(calls) > 2:
            raise ConnectionError("arm offline")
        return planar_robot.fk(q)[:2]

    arm = mik.Robot.from_function(fragile_fk, planar_robot.lower, planar_robot.upper, dims=2,
                                  origin=planar_robot.origin, reach=planar_robot.reach)
    env = envs.ReachEnv(arm, mik.SolverConfig.paper_planar())
    env.reset(options={"target": [0.5, 0.3]})  # the target is given: one fk call
    env.step(np.full(6, 4))
    with pytest.raises(ConnectionError, match="arm offline"):
        env.step(np.full(6, 4))
    np.testing.assert_array_equal(env.task.q, np.full(6, env.config.actions[4]))  # the failed step changed nothing


# --- input checks -----------------------------------------------------------------------------------


def test_bad_constructor_arguments_are_named(planar_robot: mik.Robot) -> None:
    with pytest.raises(ValueError, match=r"^action must be one of \('discrete', 'continuous'\), got 'box'$"):
        envs.ReachEnv(planar_robot, action="box")
    with pytest.raises(ValueError, match=r"^render_mode must be None \(these environments draw nothing\), got"):
        envs.MultiJointReachEnv(planar_robot, render_mode="human")
    with pytest.raises(ValueError, match=r"^steps must be >= 1, got 0"):
        envs.ReachEnv(planar_robot, max_steps=0)
    with pytest.raises(ValueError, match=r"^targets must have shape \(N, 3\), or \(N, 2\) for a planar arm, with "
                                         r"N >= 1, got \(3,\)"):
        envs.ReachEnv(planar_robot, targets=[0.5, 0.3, 0.0])
    with pytest.raises(ValueError, match=r"^targets\[1\]\[2\] must be 0 for a planar arm"):
        envs.ReachEnv(planar_robot, targets=[[0.5, 0.3, 0.0], [0.5, 0.3, 0.2]])
    with pytest.raises(ValueError, match=r"^num_envs must be >= 1, got 0$"):
        envs.ReachVectorEnv(planar_robot, 0)
    with pytest.raises(ValueError, match=r"^threads must be >= 0, got -1$"):
        envs.ReachVectorEnv(planar_robot, 2, threads=-1)
    with pytest.raises(TypeError, match=r"^robot must be a Robot, a robot spec string"):
        envs.ReachEnv(42)


def test_bad_reset_options_are_named(baxter_robot: mik.Robot) -> None:
    env = envs.ReachEnv(baxter_robot)
    with pytest.raises(ValueError, match=r'^options\["target"\] must have size 3, got 2$'):
        env.reset(options={"target": [0.5, 0.2]})
    with pytest.raises(ValueError, match=r'^options\["target"\]\[0\] = 9 lies outside the observation box'):
        env.reset(options={"target": [9.0, 0.0, 0.0]})
    q = baxter_robot.rest.copy()
    q[3] = 10.0
    with pytest.raises(ValueError, match=r"^q\[3\] \(left_e1\) must be within the limits \["):
        env.reset(options={"q": q})
    vec = envs.ReachVectorEnv(baxter_robot, 2)
    with pytest.raises(ValueError, match=r"^seed must be an int or a list of num_envs = 2 seeds, got 3 seeds$"):
        vec.reset(seed=[1, 2, 3])
    with pytest.raises(ValueError, match=r'^options\["reset_mask"\] must be a bool array of shape \(2,\)'):
        vec.reset(options={"reset_mask": np.array([1, 0])})


def test_bad_actions_are_named(planar_robot: mik.Robot) -> None:
    env = envs.ReachEnv(planar_robot)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"^actions must hold integer action indices, got dtype float64$"):
        env.step(np.full(6, 1.5))
    with pytest.raises(ValueError, match=r"^actions\[2\] must be an action index in \[0, 7\), got 7$"):
        env.step(np.array([0, 0, 7, 0, 0, 0]))
    with pytest.raises(ValueError, match=r"^actions must have size 6 \(one action index per unlocked joint\), got 5$"):
        env.step(np.zeros(5, dtype=np.int64))
    continuous = envs.ReachEnv(planar_robot, action="continuous")
    continuous.reset(seed=0)
    with pytest.raises(ValueError, match=r"^increments\[0\] must be finite, got nan$"):
        continuous.step(np.array([np.nan, 0, 0, 0, 0, 0]))
    multi = envs.MultiJointReachEnv(planar_robot)
    multi.reset(seed=0)
    actions = dict.fromkeys(multi.possible_agents, 3)
    with pytest.raises(ValueError, match=r"^actions has entries for \['elbow'\], which are not agents"):
        multi.step({**actions, "elbow": 1})
    del actions[multi.possible_agents[2]]
    with pytest.raises(ValueError, match=r"^actions has no action for agent 'joint3': every agent acts"):
        multi.step(actions)
    vec = envs.ReachVectorEnv(planar_robot, 2)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match=r"^actions must have shape \(2, 6\) \(one row per task"):
        vec.step(np.zeros((3, 6), dtype=np.int64))
    with pytest.raises(ValueError, match=r"^actions\[1\]\[0\] must be an action index in \[0, 7\), got -2$"):
        vec.step(np.array([[0] * 6, [-2] + [0] * 5]))


def test_a_step_before_reset_is_refused(planar_robot: mik.Robot) -> None:
    task = mik.ReachTask(planar_robot)
    with pytest.raises(RuntimeError, match=r"^step before the first reset$"):
        task.step(np.zeros(6, dtype=np.int64))
    with pytest.raises(IndexError, match=r"^i must be a task index in \[0, 2\), got 2$"):
        mik.ReachBatch(planar_robot, 2).task(2)


# --- pose targets ---------------------------------------------------------------------------------

#: Arms with tip frames: the Baxter with all seven joints and a continuum arm.
POSE_ARMS = {"baxter7": lambda: mik.Robot.baxter_left_arm().with_locked([]),
             "continuum_3x40": lambda: envs._robot("continuum:3x40")}


def _turned(frame: np.ndarray, degrees: float) -> np.ndarray:
    """`frame` with its orientation turned by `degrees` about the base z axis, its position kept."""
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    out = frame.copy()
    out[:3, :3] = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ frame[:3, :3]
    return out


@pytest.mark.parametrize("action", MODES)
@pytest.mark.parametrize("arm", POSE_ARMS)
def test_gymnasium_check_env_passes_with_pose_targets(arm: str, action: str) -> None:
    env = gymnasium.make(envs.ENV_ID, robot=POSE_ARMS[arm](), action=action, poses=True)
    check_env(env.unwrapped)  # with the render and close checks: the spec re-makes the env
    assert env.observation_space.shape == (9 + env.unwrapped.robot.n_joints,)


@pytest.mark.parametrize("arm", POSE_ARMS)
def test_pettingzoo_parallel_api_test_passes_with_pose_targets(arm: str) -> None:
    parallel_api_test(envs.MultiJointReachEnv(POSE_ARMS[arm](), poses=True), num_cycles=50)
    parallel_seed_test(lambda: envs.MultiJointReachEnv(POSE_ARMS[arm](), poses=True))


def test_pose_observation_holds_the_scaled_rotation_vector_to_the_target() -> None:
    arm = POSE_ARMS["baxter7"]()
    env = envs.ReachEnv(arm, poses=True)
    scale = env.config.orientation_scale
    obs, info = env.reset(seed=5)
    target = env.task.target_rotation
    env.action_space.seed(5)
    for _ in range(20):
        frame = arm.fk_pose(obs[9:])
        np.testing.assert_array_equal(obs[:3], frame[:3, 3])
        rotation_vector = mik.rotation_error(frame[:3, :3], target)
        np.testing.assert_allclose(obs[6:9], scale * rotation_vector, rtol=0, atol=1e-15)
        np.testing.assert_allclose(info["angle_error"], np.linalg.norm(rotation_vector), rtol=1e-14)
        assert env.observation_space.contains(obs)
        obs, _, _, _, info = env.step(env.action_space.sample())


def test_pose_rewards_are_the_learners_reward_on_the_six_d_error() -> None:
    arm = POSE_ARMS["baxter7"]()
    env = envs.ReachEnv(arm, poses=True)
    reward = mik.Reward(target_radius=env.config.target_radius, quantum=env.config.reward_quantum)
    env.reset(seed=2)
    env.action_space.seed(2)
    for _ in range(30):
        obs, r, terminated, truncated, info = env.step(env.action_space.sample())
        error = np.concatenate([obs[3:6] - obs[:3], obs[6:9]])
        assert not terminated
        assert r == min(-1.0, reward(float(np.linalg.norm(error))))
        np.testing.assert_array_max_ulp(info["distance"], np.linalg.norm(obs[3:6] - obs[:3]), maxulp=2)


def test_a_pose_episode_ends_only_with_the_position_and_the_angle_in_tolerance() -> None:
    arm = POSE_ARMS["baxter7"]()
    env = envs.ReachEnv(arm, poses=True)
    step = env.config.actions[5]  # the same increment for every joint: action index 5
    goal = arm.fk_pose(arm.rest + step)
    env.reset(options={"target": goal})
    _, r, terminated, _, info = env.step(np.full(7, 5))
    assert (r, terminated) == (0.0, True) and info["angle_error"] <= env.config.orientation_tolerance
    # the same position, the orientation 10 degrees off: no goal, a reward below the goal's
    env.reset(options={"target": _turned(goal, 10.0)})
    obs, r, terminated, _, info = env.step(np.full(7, 5))
    assert info["distance"] <= env.config.target_radius
    assert not terminated and r <= -1.0
    np.testing.assert_allclose(info["angle_error"], np.radians(10.0), rtol=1e-12)


def test_pose_targets_are_drawn_from_the_seed_or_from_the_given_frames() -> None:
    from marl_ik_cpp.targets import random_reachable_poses

    arm = POSE_ARMS["baxter7"]()
    a, b = envs.ReachEnv(arm, poses=True), envs.ReachEnv(arm, poses=True)
    np.testing.assert_array_equal(a.reset(seed=3)[0], b.reset(seed=3)[0])
    frames = random_reachable_poses(arm, 4, seed=1)
    env = envs.ReachEnv(arm, targets=frames, poses=True)
    for seed in range(5):
        env.reset(seed=seed)
        picked = np.eye(4)
        picked[:3, :3], picked[:3, 3] = env.task.target_rotation, env.task.target
        assert any(np.array_equal(picked, f) for f in frames)


def test_bad_pose_arguments_are_named(planar_robot: mik.Robot) -> None:
    arm = POSE_ARMS["baxter7"]()
    with pytest.raises(ValueError, match="is a planar arm: it takes position targets only"):
        envs.ReachEnv(planar_robot, poses=True)
    with pytest.raises(ValueError, match=r"targets must have shape \(N, 4, 4\) \(poses\)"):
        envs.ReachEnv(arm, targets=[[0.6, 0.5, 0.2]], poses=True)
    with pytest.raises(ValueError, match=r"targets of shape \(1, 4, 4\) are poses: pass poses=True"):
        envs.ReachEnv(arm, targets=[np.eye(4)])
    bad = np.eye(4)
    bad[0, 0] = 2.0
    with pytest.raises(ValueError, match=r"targets\[1\]\[:3, :3\] is not a rotation"):
        envs.ReachEnv(arm, targets=[np.eye(4), bad], poses=True)
    far = np.eye(4)
    far[0, 3] = 100.0
    with pytest.raises(ValueError, match=r"targets\[0\] position\[0\] = 100 lies outside the observation box"):
        envs.ReachEnv(arm, targets=[far], poses=True)
    env = envs.ReachEnv(arm, poses=True)
    with pytest.raises(ValueError, match=r'^options\["target"\]'):
        env.reset(options={"target": [0.6, 0.5, 0.2]})
    with pytest.raises(ValueError, match=r"^target"):
        mik.ReachTask(arm, poses=True).reset(np.array([0.6, 0.5, 0.2]))
