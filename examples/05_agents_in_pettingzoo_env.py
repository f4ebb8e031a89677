"""Example 5: train the paper's independent learners through the PettingZoo environment.

One Sarsa(lambda) learner per joint (an agent of ``MultiJointReachEnv``, named after
its joint), linear in the tile features of the tip position, replacing traces, the
one global reward, and the paper's reward-guided restarts (each episode starts, via
``reset(options={"q": ...})``, at the best pose found so far). No RL library is
needed: the PyPI libraries with multi-agent algorithms (Tianshou, Stable-Baselines3
with SuperSuit, AgileRL) all pull in PyTorch, so the learner is written here in
NumPy, in the environment's own terms: observations in, one action per agent out.

Then every episode's actions are replayed through the Gymnasium ``ReachEnv`` from
the same start poses: the same reward at every step, and the goal at the end. The C++ solver
solves the same target for comparison. Needs ``pip install 'marl_ik_cpp[envs]'``.

    python examples/05_agents_in_pettingzoo_env.py [--target X Y] [--seed S]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import marl_ik_cpp as mik
from marl_ik_cpp.envs import MultiJointReachEnv, ReachEnv


class IndependentSarsa:
    """One linear Sarsa(lambda) learner per agent over the same tile features."""

    def __init__(self, agents: list[str], n_features: int, n_actions: int, config: mik.SolverConfig,
                 rng: np.random.Generator) -> None:
        self.agents = agents
        self.w = np.zeros((len(agents), n_features, n_actions))  # Q(s, a) = sum over active features
        self.e = np.zeros_like(self.w)                           # eligibility traces
        self.alpha, self.gamma, self.lam = config.alpha, config.gamma, config.lambda_
        self.cutoff = config.trace_cutoff
        self.rng = rng
        self.rows = np.arange(len(agents))

    def q(self, features: np.ndarray) -> np.ndarray:
        """Q of every agent and action in the state of these features, shape (agents, actions)."""
        return self.w[:, features, :].sum(axis=1)

    def choose(self, features: np.ndarray, epsilon: float) -> np.ndarray:
        """Each agent's epsilon-greedy action (ties broken at random)."""
        q = self.q(features)
        greedy = np.array([self.rng.choice(np.flatnonzero(row == row.max())) for row in q])
        explore = self.rng.random(len(self.agents)) < epsilon
        return np.where(explore, self.rng.integers(q.shape[1], size=len(self.agents)), greedy)

    def visit(self, features: np.ndarray, actions: np.ndarray) -> None:
        """Replacing traces: e = 1 for the actions taken, 0 for the others, on the active features."""
        self.e[:, features, :] = 0.0
        self.e[self.rows[:, None], features[None, :], actions[:, None]] = 1.0

    def learn(self, delta: np.ndarray) -> None:
        self.w += self.alpha * delta[:, None, None] * self.e

    def decay(self) -> None:
        self.e *= self.gamma * self.lam
        self.e[self.e < self.cutoff] = 0.0


def train(env: MultiJointReachEnv, coder: mik.TileCoder, target: np.ndarray, seed: int) -> dict:
    """The paper's episodes through the environment, to the first greedy episode that reaches
    the goal; returns whether one did and every episode's start pose, actions and rewards."""
    c = env.config
    rng = np.random.default_rng(seed)
    team = IndependentSarsa(env.possible_agents, coder.n_features, len(c.actions), c, rng)
    features = lambda obs: np.asarray(coder.active_features(obs[:3]))  # noqa: E731 - state = tip position

    env.reset(seed=seed, options={"target": target})
    best_q, best_reward = env.task.q.copy(), env.task.reward(env.task.distance)
    epsilon, goal_hits = c.epsilon, 0
    log = []
    for _ in range(c.episodes):
        greedy = goal_hits >= c.greedy_after
        if greedy:
            epsilon = 0.0
        start = best_q.copy()
        observations, _ = env.reset(options={"target": target, "q": start})  # reward-guided restart
        s = features(observations[env.possible_agents[0]])
        a = team.choose(s, epsilon)
        team.e[:] = 0.0
        episode = {"start": start, "actions": [], "rewards": []}
        log.append(episode)
        while env.agents:
            episode["actions"].append(a.copy())
            observations, rewards, terminations, truncations, _ = env.step(dict(zip(env.agents, a)))
            agent = env.possible_agents[0]  # every agent gets the same observation and reward
            obs, r = observations[agent], rewards[agent]
            episode["rewards"].append(r)
            team.visit(s, a)
            if terminations[agent]:  # the goal is terminal
                team.learn(r - team.q(s)[team.rows, a])
                goal_hits += 1
                if greedy:
                    return {"converged": True, "log": log}
                break
            if r > best_reward:
                best_reward, best_q = r, obs[6:].copy()
                if not greedy:
                    epsilon *= 0.5
            s_next = features(obs)
            a_next = team.choose(s_next, epsilon)
            team.learn(r + c.gamma * team.q(s_next)[team.rows, a_next] - team.q(s)[team.rows, a])
            team.decay()
            s, a = s_next, a_next
    return {"converged": False, "log": log}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--target", type=float, nargs=2, default=[0.5, 0.3], help="planar target x y [m]")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()

    arm = mik.Robot.planar(n_joints=6, length=1.0)
    config = mik.SolverConfig.paper_planar()
    target = np.array([*args.target, 0.0])
    env = MultiJointReachEnv(arm, config)
    coder = mik.Solver(arm, config).tile_coder  # the solver's tile coding of the tip
    print(f"agents: {', '.join(env.possible_agents)}; actions per agent: {len(config.actions)}")

    began = time.perf_counter()
    result = train(env, coder, target, args.seed)
    seconds = time.perf_counter() - began
    log = result["log"]
    if not result["converged"]:
        print(f"status not_reached: no greedy episode reached the goal in {config.episodes} episodes")
        return
    steps = sum(len(e["actions"]) for e in log)
    print(f"independent Sarsa(lambda) through MultiJointReachEnv: status converged after {len(log)} episodes "
          f"({steps} steps) in {seconds:.2f} s")

    # Every episode's actions, replayed through the Gymnasium env from the same start pose.
    gym_env = ReachEnv(arm, config)
    for e in log:
        obs, _ = gym_env.reset(options={"target": target, "q": e["start"]})
        for a, r in zip(e["actions"], e["rewards"]):
            obs, reward, terminated, truncated, info = gym_env.step(a)
            assert reward == r, "the two environments disagree"
    last = len(log[-1]["actions"])
    print(f"replayed through ReachEnv: the same reward at each of the {steps} steps; the greedy episode "
          f"({last} step{'s' if last > 1 else ''}) ends with terminated={terminated}, reward {reward:.0f}, "
          f"error {info['distance'] * 1000:.2f} mm, q = {np.round(obs[6:], 3)}")

    res = mik.Solver(arm, config).solve(target, seed=args.seed)
    print(f"the C++ solver on the same target: status {res.status.name}, {res.episodes} episodes, "
          f"error {res.error * 1000:.2f} mm, {res.seconds * 1000:.1f} ms")


if __name__ == "__main__":
    main()
