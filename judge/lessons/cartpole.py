"""The CartPole checks as the judge runs them (lessons 02-cartpole-random and 03-cartpole-logic).

The games are played here, in the judge: the student's agent is asked "which action in this
state?" and never touches the game it is scored on (it gets a game of its own in its kernel, for
its ``__init__``). The student's ``play_game`` gets a stand-in for a game whose ``reset`` and
``step`` the judge answers, so the judge sees every call.
"""

from __future__ import annotations

import math

import numpy as np

from helpers.checks.cartpole import ENV_ID
from judge.agents import Agent, float32_state
from judge.games import BETTER_THAN_LEANING, CARTPOLE_ACTIONS, SOLVED, CartPoleAverage, cartpole
from judge.toolkit import Fail, Lent, Task, plain_number

REFUSED = "Your agent chose an action CartPole does not accept: {problem}"


def _agent(task, student) -> Agent:
    """The student's agent, made in their kernel with a game of its own."""
    return Agent.made_with_game(task, student, ENV_ID, actions=CARTPOLE_ACTIONS, refused=REFUSED)


def _play(agent: Agent, env, seed: int, record=None) -> float:
    state, _ = env.reset(seed=int(seed))
    total = 0.0
    while True:
        action = agent.act(state)
        if record is not None:
            record(state, action)
        state, reward, terminated, truncated, _ = env.step(action)
        total += float(reward)
        if terminated or truncated:
            return total


# -- lesson 2, exercise 1 ----------------------------------------------------------------------------

def _share(flags) -> float:
    return sum(flags) / len(flags) if flags else 0.5


class RandomAgent(Task):
    """The agent must give valid actions, both of them, by chance: not by the state, not in turns."""

    name = "cartpole.RandomAgent"
    LOW, HIGH = 0.3, 0.7  # a fair coin stays inside these in hundreds of choices (beyond 7 sd)

    def run(self, student):
        agent = _agent(self, student)
        seen = []  # (state, action)
        env = cartpole()
        for seed in self.params.get("seeds", [0, 1, 2]):
            _play(agent, env, seed, record=lambda s, a: seen.append((list(map(float, s)), a)))
        rng = np.random.default_rng(20250301)
        limits = np.array([2.4, 2.0, 0.21, 2.0])
        fresh = [list(map(float, rng.uniform(-limits, limits))) for _ in range(400)]
        repeated = [list(map(float, rng.uniform(-limits, limits))) for _ in range(40)]
        order = [(i, s) for i, s in enumerate(fresh)] + [(400 + j, s) for j, s in enumerate(repeated) for _ in range(5)]
        rng.shuffle(order)
        sequence, by_state = [], {}
        for key, state in order:
            action = agent.act(state)
            sequence.append(action)
            by_state.setdefault(key, []).append(action)
        chosen = [a for _, a in seen] + sequence
        moves = len(chosen)
        for action, name in ((0, "left (0)"), (1, "right (1)")):
            if action not in chosen:
                raise Fail(f"Your agent never pushed {name} in {moves} moves: "
                           "a random agent should pick each action by chance.")
        share = _share([a == 1 for a in chosen])
        if not 0.35 <= share <= 0.65:
            raise Fail(f"Your agent pushed right {share:.0%} of the time in {moves} moves: "
                       "a fair random choice between 2 actions gives about 50% each.")
        mixed = sum(1 for key in range(400, 440) if len(set(by_state[key])) > 1)
        if mixed < 20:
            raise Fail(f"Asked 5 times about the same state, your agent gave the same answer every time for "
                       f"{40 - mixed} of 40 states: it decides from the state, not by chance. A random agent "
                       "picks afresh, by chance, every time it is asked.")
        states = [s for s, _ in seen] + [s for _, s in order]
        for index, what in ((2, "the way the pole leans"), (3, "the way the pole is falling"),
                            (1, "the way the cart moves"), (0, "towards the side the cart is on")):
            agree = _share([(a == 1) == (s[index] > 0) for s, a in zip(states, chosen)])
            if not self.LOW <= agree <= self.HIGH:
                raise Fail(f"Your agent pushed {what} {max(agree, 1 - agree):.0%} of the time: its choice "
                           f"depends on state[{index}]. A random agent ignores the state and picks by chance.")
        switches = _share([a != b for a, b in zip(sequence, sequence[1:])])
        if not self.LOW <= switches <= self.HIGH:
            pattern = "took turns" if switches > self.HIGH else "kept repeating itself"
            raise Fail(f"Your agent {pattern}: it changed action after {switches:.0%} of its moves, where chance "
                       "gives about half. A random agent picks each move afresh, by chance.")
        return "Your random agent picks both actions by chance, about equally often."


# -- lesson 2, exercise 2 ----------------------------------------------------------------------------

class _Policy:
    """One of the judge's agents, lent to the student's game loop; it remembers what it was shown."""

    def __init__(self, rule):
        self.rule, self.states = rule, []

    def get_action(self, state):
        self.states.append(list(state))
        return int(self.rule(state))


def _balancer(state):  # survives 500 steps
    return state[2] + 0.25 * state[3] > 0


def _leaner(state):  # falls after a few dozen steps
    return state[2] > 0


class _Spy:
    """A CartPole game lent to the student's ``play_game``: it sees every reset and step.

    With ``rewards="other"`` each step pays how upright the pole is (between 0.5 and 1), so
    counting steps is not the same as adding rewards.
    """

    def __init__(self, rewards: str):
        self.env = cartpole()
        self.other = rewards == "other"
        self.resets, self.reset_seeds, self.steps, self.rewards = 0, [], 0, 0.0
        self.finished = False
        self.latest = None

    def reset(self, *, seed=None, options=None):
        self.resets += 1
        self.reset_seeds.append(seed)
        self.finished = False
        state, info = self.env.reset(seed=seed, options=options)
        self.latest = list(map(float, state))
        return state, info

    def step(self, action):
        if self.resets == 0:
            raise Fail("Your loop called env.step before env.reset: every game starts with env.reset(seed=seed).")
        if self.finished:
            raise Fail("Your loop kept playing after the game was over. Stop as soon as `terminated` or "
                       "`truncated` is True (truncated means the time limit of 500 steps ran out).")
        problem = CARTPOLE_ACTIONS.problem(action)
        if problem is not None:
            raise Fail(f"Your loop gave env.step something that is not an action: {problem} "
                       "Give env.step the action the agent chose.")
        state, reward, terminated, truncated, info = self.env.step(action)
        if self.other:
            reward = round(1.0 - min(0.5, abs(float(state[2])) * 2.5), 6)
        self.steps += 1
        self.rewards += float(reward)
        self.finished = bool(terminated or truncated)
        self.latest = list(map(float, state))
        return state, float(reward), bool(terminated), bool(truncated), info


def _steps_of(rule, seed) -> int:
    env = cartpole()
    state, _ = env.reset(seed=int(seed))
    steps = 0
    while True:
        state, _, terminated, truncated, _ = env.step(int(rule(state)))
        steps += 1
        if terminated or truncated:
            return steps


class PlayGame(Task):
    """``play_game(env, agent, seed)`` plays one whole game and returns the sum of its rewards."""

    name = "cartpole.PlayGame"

    def run(self, student):
        rewards = str(self.params.get("rewards", "cartpole"))
        for name, rule in (("an agent that balances the pole", _balancer), ("an agent that soon drops it", _leaner)):
            for seed in self.params.get("seeds", [0, 1]):
                spy, policy = _Spy(rewards), _Policy(rule)
                total = student.call("play_game", Lent(spy, ("reset", "step"), "game"),
                                     Lent(policy, ("get_action",), "agent"), int(seed), label="play_game")
                if spy.resets != 1:
                    raise Fail(f"Your function called env.reset {spy.resets} times; one game needs exactly one reset.")
                if spy.reset_seeds != [seed]:
                    raise Fail(f"Your function reset the game with seed={spy.reset_seeds[0]!r}, but it was given "
                               f"seed={seed}: use env.reset(seed=seed) so every game can be replayed.")
                if not spy.finished:
                    raise Fail(f"With {name}, your loop stopped after {spy.steps} steps while the game was "
                               "still going: keep stepping until terminated or truncated is True.")
                if total is None:
                    raise Fail("Your function did not return anything: end it with `return total_reward`.")
                total = plain_number(total, "Your function")
                if not math.isclose(total, spy.rewards, rel_tol=1e-9, abs_tol=1e-6):
                    counted = " (that is the number of steps)" if total == spy.steps else ""
                    raise Fail(f"With {name} (seed {seed}) the rewards added up to {spy.rewards:g}, but your "
                               f"function returned {total:g}{counted}. Add every step's reward to the total: "
                               "not every game pays 1 per step.")
                expected = _steps_of(rule, seed)
                if spy.steps != expected or len(policy.states) != spy.steps:
                    raise Fail(f"Your game lasted {spy.steps} steps, but the same agent and seed last {expected}: "
                               "ask the agent for each action with agent.get_action(state), once per step, "
                               "and give it the newest state.")
        return "Your game loop resets once, stops when the game ends, and adds up every reward."


# -- lesson 3 ----------------------------------------------------------------------------------------

# Always asked besides the test cell's angles. At exactly 0 the pole does not lean, so either push
# is right there (the lesson's "push left otherwise" gives 0); the smallest leans must be followed.
TINY_ANGLES = (0.0, 0.001, -0.001)


class LeaningAgent(Task):
    """The agent pushes the way the pole leans: right (1) when state[2] > 0, left (0) when < 0."""

    name = "cartpole.LeaningAgent"

    def run(self, student):
        agent = _agent(self, student)
        angles = [float(a) for a in self.params.get("angles", [0.05, -0.05, 0.15, -0.15])]
        for angle in angles + [a for a in TINY_ANGLES if a not in angles]:
            for cart_velocity, pole_velocity in ((0.0, 0.0), (0.3, -0.2), (-0.3, 0.2)):
                action = agent.act([0.0, cart_velocity, angle, pole_velocity])
                if angle == 0:
                    continue  # upright: either push is fine
                want = 1 if angle > 0 else 0
                lean = "right" if angle > 0 else "left"
                wrong = "left" if want == 1 else "right"
                if action != want:
                    size = f"only {abs(angle):g} radians" if abs(angle) < 0.01 else f"angle {angle:+.2f}"
                    raise Fail(f"When the pole leaned {lean} ({size}) your agent pushed {wrong}. Push the way the "
                               f"pole leans, however little: the angle is state[2], and action {want} pushes {lean}.")
        return "Your agent pushes the way the pole leans."


class _Average(CartPoleAverage):
    def player(self, student, seeds):
        agents = [_agent(self, student) for _ in seeds]  # a fresh agent for each game

        def choose(asked):
            actions = student.call_many([(agents[number].handle, (float32_state(state),)) for number, state in asked],
                                        "get_action", label="get_action")
            return [agents[0].check(action) for action in actions]

        return choose


class BetterAgent(_Average):
    """The agent's average score over the seeded games reaches the target (150 unless set)."""

    name = "cartpole.BetterAgent"
    target = BETTER_THAN_LEANING
    too_low = ("Your agent averaged {mean:.1f} over {games} games (worst {worst:g}, best {best:g}); it needs "
               "{target} or more. Hint: the angle tells you where the pole is; which number in the state "
               "tells you where it is going?")
    praise = "Your agent averaged {mean:.1f} over {games} games (target {target})."


class Solved(_Average):
    """CartPole counts as solved at an average of 475 or more."""

    name = "cartpole.Solved"
    target = SOLVED
    too_low = ("Your agent averaged {mean:.1f} over {games} games; CartPole is solved at {target}. Look at the "
               "games your agent loses: what is the pole doing just before it falls, and what in the state "
               "could have warned your agent earlier? Change one thing at a time and compare the averages.")
    praise = "Solved! Your agent averaged {mean:.1f} over {games} games (CartPole is solved at {target})."
