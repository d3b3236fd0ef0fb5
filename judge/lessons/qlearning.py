"""Lesson 7's checks as the judge runs them: the update, epsilon-greedy, epsilon decay and the agent.

Each task asks the student's kernel to run their code on exact cases (plus random ones made
from ``seed``, so hidden tests can use cases the visible ones do not) through the small
adapters of :mod:`helpers.checks.qlearning`, which turn tables and generators into plain data.
When an answer is wrong, the task tries the usual mistakes to say which one was made. The
agent's last game, the one it is scored on, is played here, out of the agent's reach.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from helpers.checks.qlearning import AGENT_PARAMETERS, GRADING_GAMES, GRADING_SETTINGS
from judge.agents import Agent
from judge.qupdate import QUpdateCheck, random_cases, which_mistake
from judge.toolkit import Fail, Task, close, shown

# Exercise 1: the Q update
# --------------------------------------------------------------------------------------------

def _random_step(rng, state, next_state):
    return (state, int(rng.integers(4)), next_state,
            float(rng.choice([0.0, 1.0, round(float(rng.uniform(-2, 2)), 2)])), bool(rng.random() < 0.4))


def _q_update_cases(seed: int, cases: int):
    """(description, q-table, (state, action, next_state, reward, terminated), learning rate, discount,
    the right new q[state, action]): the fixed cases with their stored answers, then random ones."""
    fixed = []
    q = np.zeros((16, 4))
    fixed.append(("the lesson's example: a new table, reward 20, learning rate 5%", q, (0, 2, 1, 20.0, True),
                  0.05, 0.9, 1.0))
    q = np.zeros((16, 4))
    q[14, 2], q[15] = 0.4, [0.3, 0.6, 0.2, 0.1]
    fixed.append(("the last step into the goal (terminated=True)", q, (14, 2, 15, 1.0, True), 0.5, 0.9, 0.7))
    q = np.zeros((16, 4))
    q[6, 1], q[10] = 0.2, [0.1, 0.7, 0.3, 0.5]
    fixed.append(("a step cut short by the time limit (terminated=False)", q, (6, 1, 10, 0.0, False), 0.5, 0.9, 0.415))
    q = np.zeros((16, 4))
    q[2, 3], q[1] = -0.1, [-0.8, -0.3, -0.6, -0.5]
    fixed.append(("a step where every move from the next square has a negative value", q,
                  (2, 3, 1, 0.0, False), 0.3, 0.8, -0.142))
    fixed += random_cases(np.random.default_rng(seed), cases, "a random case",
                          lambda rng: rng.uniform(-1, 1, size=(16, 4)).round(3), _random_step, (0.5, 0.99))
    return fixed


class QUpdate(QUpdateCheck):
    """Exercise 1: ``q_update(q, experience, learning_rate, discount)`` on FrozenLake 4x4 (16 squares, 4 moves)."""

    name = "qlearning.QUpdate"
    shape = (16, 4)
    place = "square"
    cases = staticmethod(_q_update_cases)

# --------------------------------------------------------------------------------------------

class _Chooser:
    """Asks the kernel for ``times`` choices of the student's epsilon_greedy with one generator."""

    def __init__(self, student):
        self.student = student

    def rng(self, seed: int):
        return self.student.call("new_rng", int(seed), label="Making a random generator")

    def picks(self, q_values, epsilon, rng, times=1) -> list[int]:
        q_values = [float(v) for v in q_values]
        answer = self.student.call("choose", q_values, float(epsilon), rng, int(times), label="Your epsilon_greedy")
        values = np.round(q_values, 3).tolist()
        if answer.get("changed_to") is not None:
            raise Fail(f"epsilon_greedy changed the q-values it was given (from {q_values} to "
                       f"{answer['changed_to']}). It should only look at them and pick an action.")
        picks = []
        for action in answer["actions"]:
            if type(action) is not int:
                if type(action) is float and any(close(action, v) for v in q_values):
                    raise Fail(f"With q-values {values}, epsilon_greedy returned {action:.3g}, which is a q-value, "
                               "not an action. Return the action's number, its position in the list (np.argmax "
                               "gives the position of the largest value).")
                raise Fail(f"With q-values {values}, epsilon_greedy returned {shown(action)}; it should return "
                           f"one action: a whole number from 0 to {len(q_values) - 1}."
                           + (" Did you forget to `return` it?" if action is None else ""))
            if not 0 <= action < len(q_values):
                raise Fail(f"With q-values {values}, epsilon_greedy returned {action}, but the actions are "
                           f"0 to {len(q_values) - 1}.")
            picks.append(action)
        return picks


class EpsilonGreedy(Task):
    """Exercise 2: ``epsilon_greedy(q_values, epsilon, rng)`` explores with chance epsilon, else picks the best.

    Params: ``seed`` (the cases and the generators).
    """

    name = "qlearning.EpsilonGreedy"

    def run(self, student):
        seed = int(self.params.get("seed", 0))
        chooser = _Chooser(student)
        cases = np.random.default_rng(seed)
        rng = chooser.rng(seed + 1)
        _check_greedy(chooser, cases, rng)
        _check_ties(chooser, rng)
        _check_always_exploring(chooser, rng)
        _check_exploring_share(chooser, rng)
        _check_reproducible(chooser, seed)
        return ("epsilon_greedy explores as often as epsilon says, picks the best action otherwise, "
                "and breaks ties at random.")


# The q-values the exploring checks choose among: action 1 is the best.
_EXPLORE_Q_VALUES = [0.1, 0.8, 0.3, 0.0]


def _check_greedy(chooser: _Chooser, cases, rng) -> None:
    """epsilon = 0: always the best action."""
    for _ in range(8):
        q_values = cases.permutation([0.9, 0.1, -0.4, 0.5]) + cases.uniform(-0.05, 0.05)
        best, worst = int(np.argmax(q_values)), int(np.argmin(q_values))
        picks = chooser.picks(q_values, 0.0, rng, 30)
        if all(p == best for p in picks):
            continue
        values = np.round(q_values, 3).tolist()
        if all(p == worst for p in picks):
            raise Fail(f"With q-values {values} and epsilon=0, your function chose action {worst}, the WORST "
                       f"one. It should choose the best, action {best}: use max (np.argmax), not min.")
        raise Fail(f"With q-values {values} and epsilon=0, your function chose {sorted(set(picks))}, but with "
                   f"epsilon=0 it should never explore: always the best action, {best}. Explore only when the "
                   "random number is LESS than epsilon (rng.random() < epsilon).")


def _check_ties(chooser: _Chooser, rng) -> None:
    """Ties: each tied best action, and nothing else."""
    for q_values in ([0.0, 0.0, 0.0, 0.0], [0.2, 0.7, 0.2, 0.7]):
        picks = Counter(chooser.picks(q_values, 0.0, rng, 200))
        tied = set(np.flatnonzero(np.array(q_values) == max(q_values)).tolist())
        if not set(picks) <= tied:
            raise Fail(f"With q-values {q_values} and epsilon=0, your function chose {sorted(picks)}, but only "
                       f"the best actions {sorted(tied)} should be chosen.")
        if set(picks) != tied:
            raise Fail(f"With q-values {q_values} and epsilon=0, actions {sorted(tied)} tie for best, but your "
                       f"function always chose {sorted(picks)}. Break ties at random: rng.choice(...) among the "
                       "positions of the best value (np.flatnonzero(q_values == np.max(q_values))). Otherwise a "
                       "new agent, whose values are all 0, always walks the same way.")


def _check_always_exploring(chooser: _Chooser, rng) -> None:
    """epsilon = 1: every action, about equally often."""
    q_values = _EXPLORE_Q_VALUES
    draws = 2000
    picks = Counter(chooser.picks(q_values, 1.0, rng, draws))
    if len(picks) <= 1:
        raise Fail(f"With epsilon=1 your function always chose action {next(iter(picks))}: it never explores. "
                   "With chance epsilon it should ignore the table and pick a random action: "
                   "if rng.random() < epsilon: ...")
    if picks[1] == 0:
        raise Fail(f"With q-values {q_values} and epsilon=1 your function never chose action 1, the best one. "
                   "A random move can be any action, the best one too: rng.integers(len(q_values)).")
    for action in range(4):
        share = picks[action] / draws
        if not 0.19 <= share <= 0.31:
            raise Fail(f"With epsilon=1 every action should be picked about 25% of the time, but your function "
                       f"picked action {action} {share:.0%} of the time ({dict(sorted(picks.items()))} in {draws} "
                       "tries). Pick the random action with rng.integers(len(q_values)), which makes every "
                       "action equally likely.")


def _check_exploring_share(chooser: _Chooser, rng) -> None:
    """epsilon in between: explores about that often."""
    for epsilon in (0.3, 0.6):
        draws = 4000
        random_share = 1 - chooser.picks(_EXPLORE_Q_VALUES, epsilon, rng, draws).count(1) / draws
        expected = epsilon * 3 / 4  # a random move picks the best action a quarter of the time
        if abs(random_share - expected) <= 0.04:
            continue
        if abs(random_share - (1 - epsilon) * 3 / 4) <= 0.04:
            raise Fail(f"With epsilon={epsilon} your function explored about {random_share / 0.75:.0%} of the "
                       f"time instead of {epsilon:.0%}: the comparison is the wrong way round. Explore when "
                       "rng.random() < epsilon.")
        raise Fail(f"With epsilon={epsilon} your function chose something other than the best action "
                   f"{random_share:.0%} of the time; it should be about {expected:.0%} (a random move "
                   f"{epsilon:.0%} of the time, which is the best action a quarter of those times). Draw one "
                   "random number with rng.random() and explore only when it is less than epsilon.")


def _check_reproducible(chooser: _Chooser, seed: int) -> None:
    """The same seed gives the same choices, so all randomness comes from rng."""
    runs = [chooser.picks([0.0, 0.0, 0.5, 0.0], 0.5, chooser.rng(seed + 2), 100) for _ in range(2)]
    if runs[0] != runs[1]:
        raise Fail("Given two random generators made with the same seed, your function made different choices. "
                   "Draw every random number from the rng it is given (rng.random(), rng.integers(), "
                   "rng.choice()), not from the random module or np.random, so that a seed repeats a training "
                   "run exactly.")


# --------------------------------------------------------------------------------------------
# Exercise 3: epsilon decay with a floor
# --------------------------------------------------------------------------------------------

# (epsilon, epsilon_decay, epsilon_min) and the right new epsilon.
_DECAY_CASES = [((1.0, 0.99, 0.05), 0.99), ((0.5, 0.9, 0.05), 0.45), ((0.0502, 0.99, 0.05), 0.05),
                ((0.05, 0.99, 0.05), 0.05), ((0.3, 1.0, 0.1), 0.3), ((0.8, 0.5, 0.0), 0.4)]


def _decayed(epsilon, decay, floor) -> float:
    return float(np.clip(epsilon * decay, floor, None))


def _decay_mistakes(epsilon, decay, floor) -> dict[str, float]:
    return {
        "it ignored the floor: epsilon went below epsilon_min. Return the larger of epsilon * epsilon_decay "
        "and epsilon_min (max(...))": epsilon * decay,
        "it used min instead of max, so epsilon drops straight to the floor: "
        "use max(epsilon * epsilon_decay, epsilon_min)": min(epsilon * decay, floor),
        "it subtracted epsilon_decay; multiply by it instead (epsilon * epsilon_decay)": max(epsilon - decay, floor),
        "it subtracted epsilon_decay and ignored the floor; multiply by it instead, and keep it at least "
        "epsilon_min": epsilon - decay,
        "it divided by epsilon_decay; multiply instead, so epsilon gets smaller": max(epsilon / decay, floor),
        "it didn't make epsilon any smaller: multiply it by epsilon_decay": max(epsilon, floor),
        "it mixed up epsilon_decay and epsilon_min": max(epsilon * floor, decay),
    }


class DecayEpsilon(Task):
    """Exercise 3: ``decay_epsilon(epsilon, epsilon_decay, epsilon_min)`` shrinks epsilon down to a floor.

    Params: ``seed`` (random cases after the fixed ones).
    """

    name = "qlearning.DecayEpsilon"

    def run(self, student):
        cases = list(_DECAY_CASES)
        rng = np.random.default_rng(int(self.params.get("seed", 0)))
        for _ in range(10):
            floor = round(float(rng.uniform(0.0, 0.2)), 3)
            case = (round(float(rng.uniform(floor, 1.0)), 3), round(float(rng.uniform(0.8, 0.999)), 3), floor)
            cases.append((case, _decayed(*case)))
        results = []
        for (epsilon, decay, floor), _ in cases:
            call = f"decay_epsilon({epsilon}, {decay}, {floor})"
            got = student.call("decay_epsilon", epsilon, decay, floor, label=call)
            if got is None:
                raise Fail(f"{call} gave None: your function worked something out but did not `return` it.")
            if type(got) not in (int, float):
                raise Fail(f"{call} gave {shown(got)}, but it should give one number: the new epsilon.")
            results.append(((epsilon, decay, floor), float(got)))
        wrong = [(case, got, right) for (case, got), (_, right) in zip(results, cases) if not close(got, right)]
        if wrong:
            (epsilon, decay, floor), got, expected = wrong[0]
            call = f"decay_epsilon({epsilon}, {decay}, {floor})"
            mistake = which_mistake(results, _decay_mistakes)
            if mistake:
                raise Fail(f"{call} should give {shown(expected)}, but gave {shown(got)}: {mistake}.")
            raise Fail(f"{call} should give {shown(expected)} (epsilon times epsilon_decay, but at least "
                       f"epsilon_min), but gave {shown(got)}.")
        # many games in a row: never below the floor, and it gets there (0.97 reaches 0.02 in 129 games)
        epsilon = 1.0
        for game in range(200):
            new = student.call("decay_epsilon", epsilon, 0.97, 0.02, label="decay_epsilon")
            if type(new) not in (int, float):
                raise Fail(f"After {game + 1} games decay_epsilon gave {shown(new)}, not a number.")
            if new < 0.02 - 1e-12:
                raise Fail(f"After {game + 1} games epsilon fell to {shown(new)}, below the floor epsilon_min=0.02.")
            if new > epsilon + 1e-12:
                raise Fail(f"After {game + 1} games epsilon grew from {epsilon} to {new}.")
            epsilon = float(new)
        if not close(epsilon, 0.02):
            raise Fail(f"After 200 games with epsilon_decay=0.97 epsilon should rest at the floor 0.02, "
                       f"but it is {epsilon}.")
        return "decay_epsilon shrinks epsilon every game and stops at the floor."


# --------------------------------------------------------------------------------------------
# Exercise 4: the Q-learning agent
# --------------------------------------------------------------------------------------------

def _square_action(action, state) -> int:
    if type(action) is not int or not 0 <= action < 4:
        raise Fail(f"In square {state} your agent's get_action returned {shown(action)}, but an action is a "
                   "whole number from 0 to 3 (left, down, right, up)."
                   + (" Did you forget to `return` it?" if action is None else ""))
    return action


def _new_agent(student, settings, name) -> Agent:
    return Agent.made_with_settings(student, settings, parameters=AGENT_PARAMETERS, name=name,
                                    example="check_q_learning_agent(QLearningAgent)", check=_square_action,
                                    state=int, label="get_action({state})")


def _train(agent: Agent, step) -> None:
    agent.adapter("train", list(step), label=f"train(Experience{tuple(step)})")


def _q_table(agent: Agent):
    """The q-table as a 16 x 4 float array: any table whose rows ``q[state]`` hold 4 numbers."""
    seen = agent.adapter("table", label="Reading agent.q")
    if seen is None:
        raise Fail("Your agent has no q-table: make it in __init__ as self.q = np.zeros((16, 4)).")
    rows = seen.get("rows")
    if rows is None or seen.get("length") not in (None, 16) or any(len(r) != 4 for r in rows):
        shape = seen.get("shape")
        size = f"has shape {tuple(shape)}" if shape else f"is a {seen.get('type')} that is not 16 rows of 4 numbers"
        raise Fail(f"agent.q {size}, but FrozenLake 4x4 has 16 squares and 4 moves: "
                   "make it with np.zeros((16, 4)).")
    if any(v is None for row in rows for v in row):
        raise Fail("agent.q holds something that is not a number. Make it with np.zeros((16, 4)).")
    return np.array(rows, dtype=float)


def _play_greedy_game(agent: Agent, env_seed: int = 0):
    """One game of FrozenLake, made here, with the agent choosing every move at epsilon 0."""
    import gymnasium as gym

    env = gym.make("FrozenLake-v1", is_slippery=False)  # the lesson's game, with its 100-step limit
    state, _ = env.reset(seed=env_seed)
    total, steps, terminated, truncated = 0.0, 0, False, False
    while not (terminated or truncated):
        state, reward, terminated, truncated, _ = env.step(agent.act(int(state)))
        total += float(reward)
        steps += 1
    return total, steps, truncated


class QLearningAgent(Task):
    """Exercise 4: a Q-learning agent class for FrozenLake 4x4 (``is_slippery=False``).

    It is taken apart (its table, train, get_action, reduce_greediness, its seed), then one agent
    per seed trains for ``games`` games with :data:`GRADING_SETTINGS` and plays one greedy game,
    which must reach the goal. Params: ``seeds``, ``games``, ``exercise``.
    """

    name = "qlearning.QLearningAgent"
    not_done = ("{exercise} isn't done yet: your agent (or one of the functions from Exercises 1 to 3 that it "
                "uses) still says `raise NotImplementedError()`. Finish it, run its cell, then run this test again.")
    crash_hint = {"AttributeError": "Keep the whole class as the exercise gives it: __init__ and the three "
                                    "methods get_action, train and reduce_greediness."}

    def run(self, student):
        seeds = [int(s) for s in self.params.get("seeds", range(3))]
        games = int(self.params.get("games") or GRADING_GAMES)
        if not seeds:
            raise Fail("Give at least one seed, for example seeds=range(3).")
        settings = dict(GRADING_SETTINGS)

        def new(seed):
            return _new_agent(student, {**settings, "seed": seed}, self.params.get("agent_name"))

        agent = new(seeds[0])
        start = _check_new_agent(agent, settings)
        _check_train_step(agent, settings, start)
        _check_get_action(agent)
        _check_follows_table(new, seeds[0])
        _check_reduce_greediness(agent, settings)
        _check_seed(new, seeds[0])
        # the real test: train, then play a game here, out of the agent's reach
        floor = np.maximum(np.cumprod(np.full(games, settings["epsilon_decay"])) * settings["epsilon"],
                           settings["epsilon_min"])
        for seed in seeds:
            agent = new(seed)
            trained = agent.adapter("train_games", games, seed, label=f"Training your agent ({games} games)")
            _check_training_epsilons(trained, floor, settings)
            agent.set("epsilon", 0.0)
            _check_greedy_game(agent, games, seed)
        return (f"Trained with {len(seeds)} different seeds for {games} games each, your agent walks from the start "
                "to the goal every time.")


def _check_new_agent(agent: Agent, settings) -> float:
    """A new agent: a table of zeros, and the epsilon it was made with (returned)."""
    q = _q_table(agent)
    if not np.all(q == 0):
        raise Fail("A new agent's q-table should be all zeros (it knows nothing yet), but it isn't.")
    start = agent.epsilon()
    if not close(start, settings["epsilon"]):
        raise Fail(f"QLearningAgent(epsilon={settings['epsilon']}, ...) should start with agent.epsilon = "
                   f"{settings['epsilon']}, but it is {shown(start)}. Store it: self.epsilon = epsilon.")
    return start


def _check_train_step(agent: Agent, settings, start: float) -> None:
    """train: one step towards the goal updates exactly one cell, with the agent's own settings."""
    _train(agent, (14, 2, 15, 1.0, True))
    q = _q_table(agent)
    expected = settings["learning_rate"] * 1.0
    if q[14, 2] == 0:
        raise Fail("After train(Experience(14, 2, 15, 1.0, True)), agent.q[14, 2] is still 0: "
                   "train should call q_update(self.q, experience, self.learning_rate, self.discount).")
    if not close(float(q[14, 2]), expected):
        raise Fail(f"After one step into the goal (reward 1) with learning_rate={settings['learning_rate']}, "
                   f"agent.q[14, 2] should be {expected}, but it is {shown(float(q[14, 2]))}. Does train use "
                   "self.learning_rate and self.discount (the values the agent was made with)?")
    if not close(agent.epsilon(), start):
        raise Fail(f"After one call of train(...), epsilon changed from {start} to {shown(agent.epsilon())}. "
                   "Epsilon shrinks once per game, in reduce_greediness, not after every step.")


def _check_get_action(agent: Agent) -> None:
    """get_action: greedy at epsilon 0 (after the step into the goal), explores at epsilon 1."""
    agent.set("epsilon", 0.0)
    action = agent.act(14)
    if action != 2:
        raise Fail(f"With epsilon=0 the agent in square 14, where it learned that 'right' (2) is best, chose "
                   f"{action}. get_action should call epsilon_greedy(self.q[state], self.epsilon, self.rng).")
    if agent.epsilon() != 0:
        raise Fail("Calling get_action changed the agent's epsilon. Epsilon shrinks once per game, in "
                   "reduce_greediness, not after every move.")
    agent.set("epsilon", 1.0)
    actions = {agent.act(14) for _ in range(100)}
    if len(actions) <= 1:
        raise Fail(f"With epsilon=1 the agent always chose {actions.pop()}: it never explores. get_action "
                   "should use self.epsilon with your epsilon_greedy.")
    if not close(agent.epsilon(), 1.0):
        raise Fail("Calling get_action changed the agent's epsilon. Epsilon shrinks once per game, in "
                   "reduce_greediness, not after every move.")


def _check_follows_table(new, seed: int) -> None:
    """After learning which move is best in each square, the agent makes that move (``new(seed)`` makes one)."""
    for shift in (1, 3):
        follower = new(seed)
        best = {state: (state + shift) % 4 for state in range(16)}
        for state, move in best.items():
            _train(follower, (state, move, state, 1.0, True))
        follower.set("epsilon", 0.0)
        for state, move in best.items():
            chose = follower.act(state)
            if chose != move:
                learned = np.round(_q_table(follower)[state], 3).tolist()
                raise Fail(f"Your agent does not follow its own q-table: it learned that move {move} is best in "
                           f"square {state} (agent.q[{state}] is {learned}), "
                           f"yet with epsilon=0 it chose {chose}. get_action should choose with "
                           "epsilon_greedy(self.q[state], self.epsilon, self.rng), not follow a fixed path.")


def _check_reduce_greediness(agent: Agent, settings) -> None:
    """reduce_greediness: by epsilon_decay each game (the agent's epsilon is 1)."""
    agent.method("reduce_greediness")
    if not close(agent.epsilon(), settings["epsilon_decay"]):
        raise Fail(f"After one reduce_greediness(), epsilon should go from 1.0 to {settings['epsilon_decay']} "
                   f"(times epsilon_decay), but it is {shown(agent.epsilon())}. Use decay_epsilon with "
                   "self.epsilon_decay and self.epsilon_min.")


def _check_seed(new, seed: int) -> None:
    """The same seed repeats the moves, another seed makes others (``new(seed)`` makes an agent)."""

    def moves(agent_seed):
        twin = new(agent_seed)
        twin.set("epsilon", 0.5)
        return [twin.act(0) for _ in range(60)]

    if moves(seed) != moves(seed):
        raise Fail("Two agents made with the same seed chose different moves. Make the agent's random generator "
                   "from its seed in __init__ (self.rng = np.random.default_rng(seed)) and give it to "
                   "epsilon_greedy in get_action.")
    if moves(seed) == moves(seed + 1):
        raise Fail(f"Agents made with seeds {seed} and {seed + 1} chose exactly the same moves: your agent "
                   "ignores its seed. Make its random generator from the seed it is given: "
                   "self.rng = np.random.default_rng(seed).")


def _check_training_epsilons(trained, floor, settings) -> None:
    """The epsilons the kernel reported after each training game are ``floor``: down once per game, to the floor."""
    games = len(floor)
    epsilons = trained.get("epsilons") if isinstance(trained, dict) else None
    if not isinstance(epsilons, list) or len(epsilons) != games or any(type(e) not in (int, float)
                                                                        for e in epsilons):
        raise Fail("While training, agent.epsilon stopped being a number. Keep it a number: "
                   "self.epsilon = decay_epsilon(...).")
    off = next((g for g, (got, want) in enumerate(zip(epsilons, floor)) if not close(got, float(want))), None)
    if off is None:
        return
    got, want = epsilons[off], float(floor[off])
    if off == 0 and got < want:
        how = ("it shrank more than once in the first game: shrink it once per game, in "
               "reduce_greediness, not after every step")
    elif want == settings["epsilon_min"] and got < want:
        how = (f"it went below epsilon_min={settings['epsilon_min']}: use decay_epsilon, which stops at "
               "the floor")
    elif want == settings["epsilon_min"]:
        how = f"it should rest at epsilon_min={settings['epsilon_min']} by then"
    else:
        how = "it should be multiplied by epsilon_decay once per game"
    raise Fail(f"After {off + 1} training games epsilon was {shown(got)}, but it should be "
               f"{shown(want)}: {how}.")


def _check_greedy_game(agent: Agent, games: int, seed: int) -> None:
    """The trained agent (at epsilon 0) plays one game here and must reach the goal."""
    total, steps, truncated = _play_greedy_game(agent)
    if total < 1:  # stop at the first failure: a stuck agent trains slowly
        how = ("ran out of time after 100 steps, walking in circles or into a wall" if truncated
               else f"fell into a hole after {steps} steps")
        raise Fail(f"After {games} training games with seed {seed}, your agent, playing greedily, did not "
                   f"reach the goal: it {how}. Check that it explores (Exercise 2, with ties broken at "
                   "random), that train changes self.q with your q_update, and that reduce_greediness uses "
                   "decay_epsilon.")
