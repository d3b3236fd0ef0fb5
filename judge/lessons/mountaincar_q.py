"""Lesson 8's checks as the judge runs them: the box number, the update, the agent, the trained agent.

The cases come with their answers worked out here; the trained agent's games are made and
played here, and the agent in the student's kernel is only asked which action to take.
"""

from __future__ import annotations

import math

import numpy as np

from helpers.checks.mountaincar_q import NEEDED, PART_SETTINGS
from judge.agents import (NOTHING_LEARNED, USES_EARLIER_EXERCISES, Agent,
                          check_first_step, check_greediness, check_seeded, first_not_followed,
                          trained_agent_info)
from judge.qupdate import QUpdateCheck, random_cases
from judge.toolkit import Fail, Task, close, shown

# Mountain Car's observation bounds, as Gymnasium stores them (float32).
LOW = np.array([-1.2, -0.07], dtype=np.float32).astype(float)
HIGH = np.array([0.6, 0.07], dtype=np.float32).astype(float)


def box(value: float, low: float, high: float, boxes: int) -> int:
    return min(max(math.floor((value - low) / (high - low) * boxes), 0), boxes - 1)


def boxes_of(observation, boxes: int) -> tuple[int, int]:
    return box(float(observation[0]), LOW[0], HIGH[0], boxes), box(float(observation[1]), LOW[1], HIGH[1], boxes)


def row_of(observation, boxes: int) -> int:
    position, velocity = boxes_of(observation, boxes)
    return position * boxes + velocity


def _near_edge(observation, boxes: int) -> bool:
    """Within rounding of a box's edge, where float32 and float64 sums may disagree."""
    for value, low, high in zip(observation, LOW, HIGH):
        place = (float(value) - low) / (high - low) * boxes
        if low < value < high and abs(place - round(place)) < 1e-4:
            return True
    return False


# --------------------------------------------------------------------------------------------
# Exercise 2: the row of the q-table for an observation
# --------------------------------------------------------------------------------------------

# (position, velocity, boxes): the start of a game, the edges, outside the range, other box counts.
STATE_CASES = [(-0.5, 0.0, 20), (-0.5, 0.0, 10), (0.6, 0.07, 20), (-1.2, -0.07, 20), (0.3, -0.03, 20),
               (-1.0, 0.05, 20), (0.55, 0.0123, 7), (-0.9, -0.061, 5), (0.45, 0.02, 1), (-0.2, 0.069, 12),
               (-1.1, -0.052, 3)]

STATE_MISTAKES = {
    "position and velocity are swapped: the row is position_box * boxes + velocity_box (the position "
    "first, as Gymnasium's DiscretizeObservation numbers them)": lambda p, v, n: v * n + p,
    "it always uses 20 boxes: use the number of boxes it is given, boxes": lambda p, v, n: p * 20 + v,
    "each position box holds `boxes` rows, so multiply by boxes, not boxes + 1": lambda p, v, n: p * (n + 1) + v,
    "each position box holds `boxes` rows, so multiply by boxes, not boxes - 1": lambda p, v, n: p * (n - 1) + v,
    "adding the two boxes is not enough (many pairs would share a row): multiply the position box by "
    "boxes first": lambda p, v, n: p + v,
    "multiplying the two boxes gives many pairs the same row: position_box * boxes + velocity_box":
        lambda p, v, n: p * v,
}


class StateOf(Task):
    """Exercise 2: ``state_of(observation, boxes)`` is ``position_box * boxes + velocity_box``.

    Params: ``seed`` (random observations after the fixed ones).
    """

    name = "mountaincar_q.StateOf"

    def run(self, student):
        rng = np.random.default_rng(int(self.params.get("seed", 0)))
        cases = list(STATE_CASES)
        while len(cases) < len(STATE_CASES) + 25:
            case = (round(float(rng.uniform(-1.3, 0.7)), 4), round(float(rng.uniform(-0.075, 0.075)), 5),
                    int(rng.choice([4, 6, 8, 10, 15, 20, 30])))
            if not _near_edge(np.float32(case[:2]), case[2]):
                cases.append(case)
        answers = []
        for position, velocity, boxes in cases:
            call = f"state_of(np.array([{position}, {velocity}]), {boxes})"
            got = student.call("state_of", np.array([position, velocity], dtype=np.float32), boxes, label=call)
            if isinstance(got, dict) and "sequence" in got:
                raise Fail(f"{call} gave {got['sequence']}, two numbers. The q-table needs one row number: "
                           "position_box * boxes + velocity_box.")
            if got is None:
                raise Fail(f"{call} gave None: your function worked out a row but did not `return` it.")
            if type(got) is float and got == int(got):
                raise Fail(f"{call} gave {got!r}, a decimal number. A row number is a whole number: use int(...).")
            if type(got) is not int:
                raise Fail(f"{call} gave {shown(got)}, but it should give one whole number: the row of the q-table.")
            answers.append(got)
        wrong = [(case, got) for case, got in zip(cases, answers) if got != row_of(np.float32(case[:2]), case[2])]
        if not wrong:
            return (f"state_of gives the right row in all {len(cases)} cases: the edges, values outside the "
                    "range and other numbers of boxes too.")
        (position, velocity, boxes), got = wrong[0]
        p, v = boxes_of(np.float32([position, velocity]), boxes)
        call = f"state_of(np.array([{position}, {velocity}]), {boxes})"
        start = (f"{call} should give {p * boxes + v} (position box {p}, velocity box {v}, with {boxes} boxes "
                 f"for each), but gave {got}")
        boxes_seen = [(boxes_of(np.float32(c[:2]), c[2]), c[2]) for c in cases]
        for advice, mistake in STATE_MISTAKES.items():
            if all(a == mistake(pv[0], pv[1], n) for (pv, n), a in zip(boxes_seen, answers)):
                raise Fail(f"{start}: {advice}.")
        if not (-1.2 <= position <= 0.6 and -0.07 <= velocity <= 0.07) or position == 0.6:
            raise Fail(f"{start}: a value outside the range, or the top value itself, goes in the first or last "
                       "box. Does your to_box from Exercise 1 pass its test?")
        raise Fail(f"{start}. Use to_box for each number, with the bounds LOW and HIGH: the position is "
                   "observation[0], the velocity observation[1].")


# --------------------------------------------------------------------------------------------
# Exercise 3: the Q update on Mountain Car steps
# --------------------------------------------------------------------------------------------

def _random_step(rng, state, next_state):
    return state, int(rng.integers(2)), next_state, -1.0, bool(rng.random() < 0.3)


def car_update_cases(seed: int, count: int, boxes: int = 10):
    """(description, q-table, step, learning rate, discount, the right new value): fixed, then random."""
    rows = boxes * boxes
    fixed = []
    q = np.zeros((rows, 2))
    fixed.append(("a first step: a new table, reward -1", q, (45, 1, 46, -1.0, False), 0.5, 0.99, -0.5))
    q = np.zeros((rows, 2))
    q[98, 1], q[99] = -10.0, [-3.0, -2.0]
    fixed.append(("the step that reaches the flag (terminated=True)", q, (98, 1, 99, -1.0, True), 0.5, 0.99, -5.5))
    q = np.zeros((rows, 2))
    q[34, 0], q[24] = -20.0, [-30.0, -25.0]
    fixed.append(("the 200th step, cut short by the time limit (terminated=False)", q, (34, 0, 24, -1.0, False),
                  0.5, 0.99, -22.875))
    fixed += random_cases(np.random.default_rng(seed), count, "a random step",
                          lambda rng: rng.uniform(-60, 0, size=(rows, 2)).round(2), _random_step, (0.8, 1.0))
    return fixed


class CarUpdate(QUpdateCheck):
    """Exercise 3: lesson 7's ``q_update`` on Mountain Car steps (10 x 10 boxes, 2 actions)."""

    name = "mountaincar_q.CarUpdate"
    shape = (100, 2)
    cases = staticmethod(car_update_cases)


# --------------------------------------------------------------------------------------------
# Exercise 4: the agent's parts
# --------------------------------------------------------------------------------------------

_PARAMETERS = ("boxes", "actions", "learning_rate", "discount", "epsilon", "epsilon_decay", "epsilon_min", "seed")
_COLUMN_HINT = ("The table has one column per action in self.actions {actions}: the column of an action is "
                "self.actions.index(action).")


def new_car(student, settings, name="") -> Agent:
    """One of the student's Mountain Car agents, asked through the lesson's adapters."""
    actions = tuple(settings.get("actions", (0, 1, 2, 3)))

    def check(got, observation):
        if type(got) is not int or got not in actions:
            column = (" That is a column of the table: return the action itself, self.actions[column]."
                      if type(got) is int and 0 <= got < len(actions) else "")
            raise Fail(f"get_action returned {shown(got)}, but this agent's actions are {actions} (0 push left, "
                       f"2 push right).{column}" + (" Did you forget to `return` it?" if got is None else ""))
        return got

    return Agent.made_with_settings(student, settings, parameters=_PARAMETERS, name=name, callable_hint=False,
                                    example="check_car_agent(MountainCarAgent)", check=check, via="act")


def _car_table(agent: Agent, boxes: int, actions) -> np.ndarray:
    rows, columns = boxes * boxes, len(actions)
    seen = agent.adapter("table", label="Reading agent.q")
    make = "np.zeros((boxes * boxes, len(actions)))"
    if seen is None:
        raise Fail(f"Your agent has no q-table: make it in __init__ as self.q = {make}.")
    shape = seen.get("shape")
    if seen.get("rows") is None or shape != [rows, columns]:
        what = f"has shape {tuple(shape)}" if shape else f"is a {seen.get('type')}, not a numpy table"
        hint = (" One row per box: the boxes are numbered with state_of, so the table is not "
                "boxes x boxes x actions." if shape and len(shape) == 3 else "")
        raise Fail(f"With boxes={boxes} and actions={tuple(actions)}, agent.q {what}, but it needs "
                   f"{rows} rows (one per box, {boxes} x {boxes}) and {columns} columns (one per "
                   f"action it uses): {make}.{hint}")
    return np.array(seen["rows"], dtype=float)


class CarAgent(Task):
    """Exercise 4: the agent's table, train, get_action, reduce_greediness and seed.

    Params: ``seed`` (which observations it is asked about).
    """

    name = "mountaincar_q.CarAgent"
    not_done = USES_EARLIER_EXERCISES

    def run(self, student):
        rng = np.random.default_rng(int(self.params.get("seed", 0)))
        boxes = 7  # not the lesson's number, so a table or a row made with a fixed number shows

        actions = PART_SETTINGS["actions"]
        column_hint = {"IndexError": _COLUMN_HINT.format(actions=tuple(actions))}

        def new(seed=0):
            return new_car(student, {"boxes": boxes, **PART_SETTINGS, "seed": seed}, self.params.get("agent_name"))

        def train(step):
            agent.train_on_observations(step, hint=column_hint)

        agent = new()
        if np.any(_car_table(agent, boxes, actions) != 0):
            raise Fail("A new agent's q-table should be all zeros (it knows nothing yet), but it isn't.")
        if not close(agent.epsilon(), PART_SETTINGS["epsilon"]):
            raise Fail(f"MountainCarAgent(epsilon={PART_SETTINGS['epsilon']}, ...) should start with agent.epsilon "
                       f"= {PART_SETTINGS['epsilon']}, but it is {shown(agent.epsilon())}. Store it: "
                       "self.epsilon = epsilon.")

        # train: one step changes exactly the row of the box the car was in, and the action's column
        used = set()  # rows already asked about: every question starts from a row of zeros

        def observation():
            return _unused_observation(rng, boxes, used)

        before, after = observation(), observation()
        train((before, 2, after, -1.0, False))
        q = _car_table(agent, boxes, actions)
        lr = PART_SETTINGS["learning_rate"]
        changed = [tuple(int(i) for i in cell) for cell in np.argwhere(q != 0)]
        p, v = boxes_of(before, boxes)
        right = (p * boxes + v, 1)  # action 2 (push right) is the second of the agent's actions (0, 2)
        start = f"[{before[0]:.3f}, {before[1]:.4f}]"
        if not changed:
            raise Fail(NOTHING_LEARNED)
        if changed != [right]:
            row, column = changed[0]
            why = _wrong_cell_reason(row, column, (p, v), after, boxes)
            raise Fail(f"With boxes={boxes}, one step from the observation {start} (position box {p}, velocity "
                       f"box {v}) and action 2 should change q[{right[0]}, 1] only, but your agent changed "
                       f"q[{row}, {column}]: {why}.")
        check_first_step(agent, q, right, lr, PART_SETTINGS["epsilon"])

        # get_action follows the table at epsilon 0
        cases = ((observation(), int(rng.choice(actions))) for _ in range(4))
        missed = first_not_followed(agent, train, cases, actions)
        if missed is not None:
            obs, best, chose = missed
            row = row_of(obs, boxes)
            raise Fail(f"Your agent learned that action {best} is best in the box of {obs.round(4).tolist()} "
                       f"(agent.q[{row}] is {_car_table(agent, boxes, actions)[row].round(3).tolist()}), yet with "
                       f"epsilon 0 it chose {chose}. get_action should choose with epsilon_greedy from "
                       "self.q[state_of(observation, self.boxes)], self.epsilon and self.rng.")
        obs = observation()
        check_greediness(agent, obs, PART_SETTINGS["epsilon_decay"])

        # its own random numbers, from its seed
        obs = observation()
        check_seeded(lambda seed: [new(seed).act(obs) for _ in range(40)], 3, 4)
        return ("Your agent keeps one row per box, learns in the row of the box the car was in, follows its "
                "table, explores with epsilon and repeats itself with the same seed.")


def _unused_observation(rng, boxes: int, used: set):
    """An observation away from the box edges, in a box whose row (and its swapped row) is not in ``used`` yet.

    Both rows join ``used``: every question starts from a row of zeros.
    """
    while True:
        obs = np.float32([rng.uniform(-1.1, 0.5), rng.uniform(-0.06, 0.06)])
        p, v = boxes_of(obs, boxes)
        if p != v and not _near_edge(obs, boxes) and {p * boxes + v, v * boxes + p}.isdisjoint(used):
            used.update({p * boxes + v, v * boxes + p})
            return obs


def _wrong_cell_reason(row: int, column: int, start_boxes, after, boxes: int) -> str:
    """Why one step changed q[row, column] instead of the cell of action 2 in the start's box ``start_boxes``."""
    p, v = start_boxes
    if row == v * boxes + p:
        return ("position and velocity are swapped: the row is position_box * boxes + velocity_box "
                "(use your state_of)")
    if row == row_of(after, boxes):
        return "that is the row of next_state: update the row of the box the car was in, experience.state"
    if column != 1:
        return (f"the column of action 2 is 1, its place in self.actions (0, 2), not {column}: "
                "use self.actions.index(action)")
    return "use state_of(observation, self.boxes) to find the row"


# --------------------------------------------------------------------------------------------
# Exercise 4: the trained agent drives
# --------------------------------------------------------------------------------------------

def play(choose, seed: int):
    """One game of MountainCar-v0 made here; ``choose(observation)`` gives each action.

    Returns (reached the flag, steps, the observations seen).
    """
    import gymnasium as gym

    env = gym.make("MountainCar-v0")
    observation, _ = env.reset(seed=seed)
    seen, steps = [], 0
    terminated = truncated = False
    while not (terminated or truncated):
        seen.append(observation)
        observation, _, terminated, truncated, _ = env.step(choose(observation))
        steps += 1
    env.close()
    return bool(terminated), steps, seen


class TrainedAgent(Task):
    """Exercise 4: the agent trained in the notebook reaches the flag in ``needed`` of the seeded games.

    Params: ``seeds``, ``needed``.
    """

    name = "mountaincar_q.TrainedAgent"

    def run(self, student):
        seeds = [int(s) for s in self.params.get("seeds", range(10))]
        needed = min(int(self.params.get("needed", NEEDED)), len(seeds))
        if not seeds:
            raise Fail("Give at least one seed, for example seeds=range(10).")
        info = trained_agent_info(student, self.exercise, "Exercises 1 to 4", "MountainCarAgent")
        boxes, table = info.get("boxes"), info.get("table")
        if type(boxes) is not int or boxes < 1:
            raise Fail(f"agent.boxes is {shown(boxes)}; store the number of boxes in __init__: self.boxes = boxes.")
        columns = len(info.get("actions") or []) or 2
        if not table or table.get("rows") is None or table.get("shape") != [boxes * boxes, columns]:
            raise Fail(f"agent.q should be a numpy table of {boxes * boxes} rows and {columns} columns; it "
                       f"{'is missing' if not table else 'has shape ' + str(table.get('shape'))}. Check Exercise 4.")
        actions = info.get("actions")
        if not isinstance(actions, list) or not actions or any(a not in (0, 1, 2) for a in actions) \
                or len(set(actions)) != len(actions):
            raise Fail(f"agent.actions is {shown(actions)}; it should list the actions the agent uses, e.g. (0, 2). "
                       "Store it in __init__: self.actions = actions.")
        q = np.array(table["rows"], dtype=float)
        if np.all(q == 0):
            raise Fail("Your agent's q-table is still all zeros: it has not learned anything. Run the training "
                       "cell above (it trains `agent`), then this test.")

        def from_table(observation):  # the table's best action; ties: the first
            return actions[int(np.argmax(q[row_of(observation, boxes)]))]

        results = {seed: play(from_table, seed) for seed in seeds}
        # The agent itself must make those moves: one question per game, all its positions at once.
        moves = off = 0
        for _, _, seen in results.values():
            game_moves, game_off = _moves_off_table(student, seen, q, actions, boxes)
            moves, off = moves + game_moves, off + game_off
        if off > 0.05 * max(moves, 1):
            raise Fail(f"In {off} of {moves} moves your agent, playing greedily (epsilon 0), did not choose the "
                       "best action of its own q-table row. get_action should choose from "
                       "self.q[state_of(observation, self.boxes)], with the position first and the velocity second.")
        reached = [seed for seed, (flag, _, _) in results.items() if flag]
        if len(reached) < needed:
            missed = [seed for seed in seeds if seed not in reached]
            raise Fail(f"Playing greedily, your trained agent reached the flag in {len(reached)} of {len(seeds)} "
                       f"games, but it needs {needed}. It ran out of time (200 steps) in the games with seeds "
                       f"{missed[:5]}. Train it with the lesson's settings (the training cell), and check that train "
                       "uses the rows of both observations and passes experience.terminated on to q_update.")
        steps = np.mean([results[s][1] for s in reached])
        return (f"Your trained agent reached the flag in {len(reached)} of {len(seeds)} games, in {steps:.0f} "
                f"steps on average (a score of {-steps:.0f}).")


def _moves_off_table(student, seen, q, actions, boxes: int) -> tuple[int, int]:
    """The agent's own choices in one game's observations ``seen``, asked at once: (moves away from the box
    edges, those of them that are not the best action of its table's row)."""
    chosen = student.call("act_many", np.asarray(seen, dtype=np.float32), label="Your agent's get_action")
    if not isinstance(chosen, list) or len(chosen) != len(seen) or any(a not in actions for a in chosen):
        bad = next((a for a in chosen if a not in actions), chosen) if isinstance(chosen, list) else chosen
        raise Fail(f"get_action returned {shown(bad)}, but your agent's actions are {tuple(actions)}."
                   + (" Did you forget to `return` it?" if bad is None else ""))
    moves = off = 0
    for observation, action in zip(seen, chosen):
        if not _near_edge(observation, boxes):
            row = q[row_of(observation, boxes)]
            moves += 1
            off += row[actions.index(action)] != row.max()
    return moves, off
