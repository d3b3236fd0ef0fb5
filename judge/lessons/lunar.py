"""Lesson 12's checks as the judge runs them: the pilot's tiers, the update, the agent, the trained agent.

The games are made and played here; the pilot or agent in the student's kernel is only asked
which engine to fire in each state. The agent's parts are checked with the student's own
``state_of``: the judge asks it for the rows of real states and checks that training changes the
row of the state the lander was in.
"""

from __future__ import annotations

import itertools

import numpy as np
from gymnasium.spaces import Discrete

from helpers.checks.lunar import BETTER_THAN_RANDOM, ENV_ID, MAX_ROWS, PART_SETTINGS, POSITIVE, SOLVED, TRAINED_TARGET
from helpers.checks.qlearning import AGENT_PARAMETERS
from judge.agents import (NOTHING_LEARNED, USES_EARLIER_EXERCISES, Actions, Agent,
                          check_first_step, check_greediness, check_seeded, first_not_followed,
                          trained_agent_info)
from judge.qupdate import QUpdateCheck, random_cases
from judge.toolkit import Fail, Task, close, shown

ACTIONS = {0: "do nothing", 1: "fire the left engine", 2: "fire the main engine", 3: "fire the right engine"}


def _game():
    import gymnasium as gym

    from helpers.quiet import silence_pygame

    silence_pygame()
    return gym.make(ENV_ID)  # with its 1000-step limit


ENGINES = Actions(Discrete(4), ACTIONS, who="it",
                  wants="one whole number from 0 to 3 (0 nothing, 1 left engine, 2 main engine, 3 right engine)",
                  fallback=lambda action: f"{action!r} is not one of the actions 0, 1, 2, 3.")


def play(choose, seed: int) -> tuple[float, int, bool]:
    """One game made here; ``choose(state)`` gives each action. Returns (score, steps, landed or crashed)."""
    env = _game()
    state, _ = env.reset(seed=int(seed))
    total, steps, terminated, truncated = 0.0, 0, False, False
    while not (terminated or truncated):
        action = choose(state)
        state, reward, terminated, truncated, _ = env.step(action)
        total += float(reward)
        steps += 1
    env.close()
    return total, steps, bool(terminated)


# --------------------------------------------------------------------------------------------
# Exercise 1: the pilot, in tiers
# --------------------------------------------------------------------------------------------

class _Tier(Task):
    target = 0
    too_low = praise = ""

    def crash_hint(self, error) -> str:
        if error.kind != "HeuristicNotAllowed":
            return ""
        name = str(self.params.get("agent_name") or "your class")
        return (f"{name}'s get_action asks Gymnasium's heuristic (directly or through built_in_pilot) which engine "
                "to fire: that is Gymnasium's pilot, not yours. Exercise 1 asks for rules of your own: if ... "
                "return ... on the angle, the speeds and the height.")

    def run(self, student):
        name = str(self.params.get("agent_name") or "your class")
        pilot = Agent.made_with_game(self, student, ENV_ID, actions=ENGINES,
                                     refused=f"{name}'s get_action chose an action LunarLander does not accept: "
                                             "{problem}")
        seeds = [int(s) for s in self.params.get("seeds", range(10))]
        if not seeds:
            raise Fail("This check needs at least one seed, for example seeds=range(10).")
        scores = [play(pilot.act, seed)[0] for seed in seeds]
        facts = dict(mean=float(np.mean(scores)), games=len(scores), worst=min(scores), best=max(scores),
                     target=self.target)
        if facts["mean"] < self.target:
            raise Fail(self.too_low.format(**facts))
        return self.praise.format(**facts)


class BetterThanRandom(_Tier):
    """The first tier: an average of -120 or more (a random pilot averages about -190)."""

    name = "lunar.BetterThanRandom"
    target = BETTER_THAN_RANDOM
    too_low = ("Your pilot averaged {mean:.1f} over {games} games (worst {worst:.1f}, best {best:.1f}); it needs "
               "{target} or more (a random pilot averages about -190). Look at how it crashes: is it falling "
               "too fast (state[3]), or tipping over (state[4] and state[5])?")
    praise = "Your pilot averaged {mean:.1f} over {games} games: clearly better than random (target {target})."


class Positive(_Tier):
    """The second tier: a positive average."""

    name = "lunar.Positive"
    target = POSITIVE
    too_low = ("Your pilot averaged {mean:.1f} over {games} games (worst {worst:.1f}, best {best:.1f}); this part "
               "needs an average above {target}. Watch a game: a lander that tips over, drifts away from the pad "
               "or hits the ground fast loses 100 points. Keep it upright first (the angle and how fast it "
               "turns), then slow the fall more the closer it gets to the ground (the height, state[1]).")
    praise = "Your pilot averaged {mean:.1f} over {games} games: a positive score (target above {target})."


class Solved(_Tier):
    """The stretch goal: an average of 200 or more."""

    name = "lunar.Solved"
    target = SOLVED
    too_low = ("Your pilot averaged {mean:.1f} over {games} games; LunarLander is solved at {target}. To get there "
               "the lander must land on the pad, between the flags, every time: lean a little towards the pad "
               "(state[0]) and against the sideways drift (state[2]), and cut the engines once a leg touches "
               "(state[6], state[7]).")
    praise = "Solved! Your pilot averaged {mean:.1f} over {games} games (LunarLander is solved at {target})."


# --------------------------------------------------------------------------------------------
# Exercise 2: the Q update on Lunar Lander steps
# --------------------------------------------------------------------------------------------

ROWS = 162  # the lesson's suggested table (2 x 3 x 3 x 3 x 3 boxes); any table works for q_update


def _random_step(rng, state, next_state):
    terminated = bool(rng.random() < 0.35)
    reward = float(rng.choice([-100.0, 100.0])) if terminated else round(float(rng.uniform(-3, 3)), 2)
    return state, int(rng.integers(4)), next_state, reward, terminated


def lander_update_cases(seed: int, count: int):
    """(description, q-table, step, learning rate, discount, the right new value): fixed, then random."""
    fixed = []
    q = np.zeros((ROWS, 4))
    fixed.append(("a first step: a new table, the main engine costs fuel (reward -0.3)", q,
                  (40, 2, 41, -0.3, False), 0.1, 0.99, -0.03))
    q = np.zeros((ROWS, 4))
    q[13, 0], q[4] = -2.0, [5.0, 8.0, 6.0, 7.0]
    fixed.append(("a crash: the lander hit the ground (reward -100, terminated=True)", q,
                  (13, 0, 4, -100.0, True), 0.5, 0.99, -51.0))
    q = np.zeros((ROWS, 4))
    q[70, 1], q[71] = 3.0, [4.0, 2.0, 10.0, 1.0]
    fixed.append(("the 1000th step, cut short by the time limit (terminated=False)", q, (70, 1, 71, 1.5, False),
                  0.5, 0.9, 6.75))
    q = np.zeros((ROWS, 4))
    q[100, 0], q[101] = 20.0, [30.0, 25.0, 40.0, 35.0]
    fixed.append(("a landing: the lander came to rest (reward +100, terminated=True)", q,
                  (100, 0, 101, 100.0, True), 0.2, 0.99, 36.0))
    fixed += random_cases(np.random.default_rng(seed), count, "a random step",
                          lambda rng: rng.uniform(-50, 50, size=(ROWS, 4)).round(2), _random_step, (0.8, 1.0))
    return fixed


class LanderUpdate(QUpdateCheck):
    """Exercise 2: lesson 7's ``q_update`` on Lunar Lander steps (162 rows, 4 actions)."""

    name = "lunar.LanderUpdate"
    shape = (ROWS, 4)
    cases = staticmethod(lander_update_cases)


# --------------------------------------------------------------------------------------------
# Exercise 3: the agent's parts, with the student's own state_of
# --------------------------------------------------------------------------------------------

def sample_states(seed: int, games: int = 6) -> list[np.ndarray]:
    """States from real games (random engines), to ask the student's ``state_of`` about."""
    rng = np.random.default_rng(seed)
    env = _game()
    states = []
    for game in range(games):
        state, _ = env.reset(seed=int(seed) * 100 + game)
        done = False
        while not done:
            states.append(state)
            state, _, terminated, truncated, _ = env.step(int(rng.integers(4)))
            done = terminated or truncated
    env.close()
    return states


def too_big(rows: int) -> str:
    return (f"agent.q has {rows:,} rows: the lesson's 200 training games take about 50,000 steps in all, so "
            "most rows would never be visited and stay 0 (and a table that big is too slow to check). Keep it "
            "coarse: 4 to 6 values, 2 or 3 boxes each, a few hundred rows (2 x 3 x 3 x 3 x 3 = 162).")


def _engine(action, state) -> int:
    problem = ENGINES.problem(action)
    if problem is not None:
        raise Fail(f"Your agent's get_action chose something LunarLander does not accept: {problem}"
                   + (" Did you forget to `return` it?" if action is None else ""))
    return action


def _new_lander(student, settings, name) -> Agent:
    return Agent.made_with_settings(student, settings, parameters=AGENT_PARAMETERS, name=name, callable_hint=False,
                                    example="check_lander_agent(LanderAgent, state_of)", check=_engine, via="act")


def _table_info(agent: Agent) -> dict:
    """The table's shape and nonzero cells: the judge never reads the whole table, only the rows it asks about."""
    seen = agent.adapter("table", label="Reading agent.q")
    make = "np.zeros((ROWS, 4))"
    if seen is None:
        raise Fail(f"Your agent has no q-table: make it in __init__ as self.q = {make}, one row per box.")
    shape = seen.get("shape")
    if not shape or len(shape) != 2 or shape[1] != 4 or shape[0] < 2:
        what = f"has shape {tuple(shape)}" if shape else f"is a {seen.get('type')}, not a numpy table"
        hint = (" One row per box: state_of numbers the boxes, so the table is not one dimension per value."
                if shape and len(shape) > 2 else "")
        raise Fail(f"agent.q {what}, but it needs one row per box (ROWS rows) and 4 columns, one per action: "
                   f"{make}.{hint}")
    if shape[0] > MAX_ROWS:
        raise Fail(too_big(shape[0]))
    if seen.get("nonzero") is None:
        raise Fail(f"agent.q holds things that are not numbers: make it with {make}.")
    return seen


def _cells(agent: Agent) -> dict:
    """The nonzero cells of the table: {(row, column): value}."""
    return {(r, c): v for r, c, v in _table_info(agent)["cells"]}


ROW_HINT = {"IndexError": "A row of the table is one whole number: train should turn both observations into rows "
                          "with state_of, then give q_update helpers.Experience(row, action, next_row, reward, "
                          "terminated)."}


def chosen_problem(chosen) -> str | None:
    """What is wrong with CHOSEN as the judge got it (a list of [index, low, high, boxes]), or None."""
    if not isinstance(chosen, list) or not chosen:
        return (f"CHOSEN should be a list of (index, low, high, boxes), one for each value the agent looks at, "
                f"but it is {chosen}.")
    indexes = [entry[0] for entry in chosen]
    for index in indexes:
        if indexes.count(index) > 1:
            return (f"In CHOSEN, index {index} appears {indexes.count(index)} times: give each value of the state "
                    "one entry, with its range and its number of boxes.")
    for entry in chosen:
        index, low, high, boxes = entry
        entry_words = f"({index}, {low:g}, {high:g}, {boxes})"
        if not 0 <= index <= 7:
            return f"In CHOSEN, {entry_words} has index {index}, but the state has 8 values, 0 to 7."
        if not low < high:
            return f"In CHOSEN, {entry_words} has low {low:g} and high {high:g}: low must be below high."
        if boxes < 2:
            return f"In CHOSEN, {entry_words} has {boxes} box: one box tells the agent nothing. Use 2 or 3."
    return None


class LanderAgent(Task):
    """Exercise 3: ``state_of`` on real states, then the agent's table, train, get_action, epsilon and seed.

    Params: ``seed`` (which games the states come from).
    """

    name = "lunar.LanderAgent"
    not_done = USES_EARLIER_EXERCISES

    def _row_of(self, student, state, rows) -> int:
        values = np.round(np.asarray(state, dtype=float), 3).tolist()
        row = student.call("state_of", np.float32(state), label=f"state_of({values})")
        if row is None:
            raise Fail(f"state_of({values}) gave None: your function worked out a row but did not `return` it.")
        if type(row) is float and row == int(row):
            raise Fail(f"state_of({values}) gave {row!r}, a decimal number. A row number is a whole number: use "
                       "int(...).")
        if type(row) is not int:
            raise Fail(f"state_of({values}) gave {shown(row)}, but it should give one whole number: a row of the "
                       "q-table.")
        if not 0 <= row < rows:
            raise Fail(f"state_of({values}) gave row {row}, but the agent's table has rows 0 to {rows - 1}. "
                       "Make the table with ROWS rows, the product of your numbers of boxes, and number the boxes "
                       "from 0: row = row * boxes + box, value by value.")
        return row

    def _one_row_per_combination(self, student, chosen, base, rows, seed) -> None:
        """One state in the middle of each combination of boxes (400 at most) must get a row of its own."""
        sizes = [boxes for _, _, _, boxes in chosen]
        if int(np.prod(sizes)) <= 400:
            combinations = list(itertools.product(*(range(size) for size in sizes)))
        else:
            rng = np.random.default_rng(seed + 2)
            combinations = sorted({tuple(int(rng.integers(size)) for size in sizes) for _ in range(400)})
        owner = {}
        for combination in combinations:
            state = np.array(base, dtype=np.float32)
            for (index, low, high, boxes), box in zip(chosen, combination):
                state[index] = low + (box + 0.5) * (high - low) / boxes
            row = self._row_of(student, state, rows)
            if row in owner:
                raise Fail(f"state_of gave row {row} both to a state in boxes {owner[row]} and to one in boxes "
                           f"{combination} (one box for each entry of CHOSEN, in order). Each combination of "
                           "boxes needs a row of its own, or the agent mixes up what it learns in them. Number "
                           "them like the digits of a number: row = 0, then for each entry of CHOSEN, "
                           "row = row * boxes + box (not row + box).")
            owner[row] = combination

    def run(self, student):
        seed = int(self.params.get("seed", 0))

        def new(agent_seed=0):
            return _new_lander(student, {**PART_SETTINGS, "seed": agent_seed}, self.params.get("agent_name"))

        def train(step):
            agent.train_on_observations(step, hint=ROW_HINT)

        chosen = self.params.get("chosen")
        if chosen is not None and chosen_problem(chosen):
            raise Fail(chosen_problem(chosen))
        agent = new()
        rows = _check_new_lander(agent, chosen)

        states = sample_states(seed)
        picked = [states[i] for i in np.random.default_rng(seed).choice(len(states), size=min(60, len(states)),
                                                                         replace=False)]
        row_of = {i: self._row_of(student, s, rows) for i, s in enumerate(picked)}
        used = set(row_of.values())
        if len(used) < 2:
            raise Fail(f"state_of gave the same row, {used.pop()}, for {len(picked)} different states of real games: "
                       "the agent could not tell them apart. Use a few values of the state (the angle, the speeds, "
                       "the height), each in a few boxes.")
        again = self._row_of(student, picked[0], rows)
        if again != row_of[0]:
            raise Fail("state_of gave two different rows for the same state: it should depend only on the state.")
        if chosen is not None:
            self._one_row_per_combination(student, chosen, picked[0], rows, seed)

        # train: one step changes exactly the row of the box the lander was in, and the action's column
        pairs = [(i, j) for i in row_of for j in row_of if row_of[i] != row_of[j]]
        i, j = pairs[0]
        before, after = picked[i], picked[j]
        action = 2
        train((before, action, after, -1.0, False))
        q = _cells(agent)
        lr = PART_SETTINGS["learning_rate"]
        changed = sorted(q)
        right = (row_of[i], action)
        start = np.round(np.asarray(before, dtype=float), 3).tolist()
        if not changed:
            raise Fail(NOTHING_LEARNED)
        if changed != [right]:
            row, column = changed[0]
            why = ("that is the row of next_state: update the row of the box the lander was in, experience.state"
                   if row == row_of[j] else
                   f"the column should be the action itself, {action} (the table has one column per action)"
                   if column != action else
                   "use state_of(observation) to find the row, the same function get_action uses")
            raise Fail(f"One step from the state {start} (your state_of gives row {row_of[i]}) with action {action} "
                       f"should change q[{right[0]}, {action}] only, but your agent changed q[{row}, {column}]: "
                       f"{why}.")
        check_first_step(agent, q, right, lr, PART_SETTINGS["epsilon"])

        # get_action follows the table at epsilon 0: in fresh boxes, make one action the best
        rng = np.random.default_rng(seed + 1)
        fresh = list(dict.fromkeys(row_of[k] for k in row_of if row_of[k] not in (row_of[i], row_of[j])))[:4]
        state_in = {row: picked[next(k for k in row_of if row_of[k] == row)] for row in fresh}
        missed = first_not_followed(agent, train, ((state_in[row], int(rng.integers(4))) for row in fresh), ACTIONS)
        if missed is not None:
            state, best, chose = missed
            row = next(row for row in fresh if state_in[row] is state)
            learned = agent.adapter("row", int(row), label="Reading agent.q")
            raise Fail(f"Your agent learned that action {best} is best in row {row} (the row state_of gives for "
                       f"{np.round(np.asarray(state, dtype=float), 3).tolist()}; agent.q[{row}] is "
                       f"{np.round(learned, 3).tolist()}), yet with epsilon 0 it chose {chose}. get_action "
                       "should choose with epsilon_greedy from self.q[state_of(observation)], self.epsilon and "
                       "self.rng.")
        check_greediness(agent, picked[0], PART_SETTINGS["epsilon_decay"])
        check_seeded(lambda agent_seed: [new(agent_seed).act(picked[0]) for _ in range(40)], 3, 4)
        return (f"Your agent keeps one row per box ({rows} rows; {len(used)} of them used by {len(picked)} states "
                "of real games), learns in the row of the state the lander was in, follows its table, explores "
                "with epsilon and repeats itself with the same seed.")


def _check_new_lander(agent: Agent, chosen) -> int:
    """A new agent: a table of zeros with a row for each combination of boxes of ``chosen``, and the epsilon it
    was made with. Returns the table's number of rows."""
    table = _table_info(agent)
    rows = table["shape"][0]
    if table["nonzero"]:
        raise Fail("A new agent's q-table should be all zeros (it knows nothing yet), but it isn't.")
    if chosen is not None:
        sizes = [boxes for _, _, _, boxes in chosen]
        if rows < int(np.prod(sizes)):
            raise Fail(f"agent.q has {rows} rows, but your CHOSEN makes {' x '.join(map(str, sizes))} = "
                       f"{int(np.prod(sizes))} combinations of boxes, one row each: ROWS should be the product "
                       "of your numbers of boxes.")
    if not close(agent.epsilon(), PART_SETTINGS["epsilon"]):
        raise Fail(f"LanderAgent(epsilon={PART_SETTINGS['epsilon']}, ...) should start with agent.epsilon = "
                   f"{PART_SETTINGS['epsilon']}, but it is {shown(agent.epsilon())}. Store it: "
                   "self.epsilon = epsilon.")
    return rows


# --------------------------------------------------------------------------------------------
# Exercise 3: the trained agent flies
# --------------------------------------------------------------------------------------------

class TrainedLander(Task):
    """Exercise 3: the agent trained in the notebook, playing greedily, has a median score of ``target`` or more.

    Params: ``seeds``, ``target``.
    """

    name = "lunar.TrainedLander"

    def run(self, student):
        seeds = [int(s) for s in self.params.get("seeds", range(10))]
        target = max(float(self.params.get("target", TRAINED_TARGET)), TRAINED_TARGET)
        if not seeds:
            raise Fail("Give at least one seed, for example seeds=range(10).")
        info = trained_agent_info(student, self.exercise, "Exercises 2 and 3", "LanderAgent")
        table = info.get("table")
        shape = (table or {}).get("shape")
        if not shape or len(shape) != 2:
            raise Fail("agent.q should be a numpy table with one row per box and 4 columns. Check Exercise 3.")
        if shape[0] > MAX_ROWS:
            raise Fail(too_big(shape[0]))
        if table.get("nonzero") == 0:
            raise Fail("Your agent's q-table is still all zeros: it has not learned anything. Run the training "
                       "cell above (it trains `agent`), then this test.")

        def choose(state):
            action = student.call("act", np.asarray(state, dtype=np.float32), label="Your agent's get_action")
            problem = ENGINES.problem(action)
            if problem is not None:
                raise Fail(f"Your agent's get_action chose something LunarLander does not accept: {problem}")
            return action

        results = [play(choose, seed) for seed in seeds]
        scores = [score for score, _, _ in results]
        median, mean = float(np.median(scores)), float(np.mean(scores))
        timed_out = sum(1 for _, _, ended in results if not ended)
        if median < target:
            hover = f" In {timed_out} of them it was still flying after 1000 steps." if timed_out else ""
            raise Fail(f"Playing greedily, your trained agent's median score over {len(seeds)} games was {median:.1f} "
                       f"(half its games scored less, half more; the average was {mean:.1f}); it needs a median of "
                       f"{target:g} or more (a random pilot's median is about -170, a lander that never fires about "
                       f"-125).{hover} Train it with the lesson's settings (the training cell), and check that "
                       "state_of uses the values that matter (the angle, the speeds, the height) with a few boxes "
                       "each, and that train passes experience.terminated on to q_update.")
        return (f"Playing greedily, your trained agent's median score over {len(seeds)} games was {median:.1f} "
                f"(target {target:g}; the average was {mean:.1f}; a random pilot's median is about -170).")
