"""The Mountain Car checks as the judge runs them (lesson 06-mountain-car).

The games are played here, in the judge: the student's agent is only asked "which action in this
state?". The box function is asked about exact cases (edges included) and random ones, and a wrong
answer is compared with the usual mistakes to say which one was made.
"""

from __future__ import annotations

import math

import numpy as np

from helpers.checks.mountaincar import CONTINUOUS_ID, DISCRETE_ID
from judge.agents import Agent
from judge.games import CONTINUOUS_CAR_ACTIONS, MOUNTAIN_CAR_ACTIONS, MOUNTAIN_CAR_STEPS, mountain_car
from judge.toolkit import Fail, Task

FLAG = 0.5  # the goal position
_NAMES = MOUNTAIN_CAR_ACTIONS.names
_LIMITS = np.array([[-1.2, -0.07], [0.6, 0.07]])  # the lowest and highest position and velocity


def _agent(task, student, env_id, actions) -> Agent:
    """The student's agent, made in their kernel with a game of its own."""
    return Agent.made_with_game(task, student, env_id, actions=actions,
                                refused=f"Your agent chose an action {env_id} does not accept: {{problem}}")


def _probe_states(rng, count):
    return [list(map(float, rng.uniform(_LIMITS[0], _LIMITS[1]))) for _ in range(count)]


def _ask_repeatedly(agent, rng, fresh=200, repeated=40, times=5):
    """Actions for fresh states, and ``times`` answers for each of ``repeated`` states, in shuffled order."""
    states = _probe_states(rng, fresh + repeated)
    order = [(i, s) for i, s in enumerate(states[:fresh])]
    order += [(fresh + j, s) for j, s in enumerate(states[fresh:]) for _ in range(times)]
    rng.shuffle(order)
    sequence, by_state = [], {}
    for key, state in order:
        action = agent.act(state)
        sequence.append((state, action))
        by_state.setdefault(key, []).append(action)
    same = sum(1 for key in range(fresh, fresh + repeated) if len({repr(a) for a in by_state[key]}) == 1)
    return sequence, same


def _share(flags) -> float:
    flags = list(flags)
    return sum(flags) / len(flags) if flags else 0.5


class RandomDiscrete(Task):
    """Exercise 1: a random agent for MountainCar-v0: valid actions, all three, by chance."""

    name = "mountaincar.RandomDiscrete"

    def run(self, student):
        agent = _agent(self, student, DISCRETE_ID, MOUNTAIN_CAR_ACTIONS)
        played = []  # (state, action)
        game = mountain_car()
        for seed in self.params.get("seeds", [0, 1]):
            state, over = game.reset(seed=int(seed))[0], False
            while not over:
                action = agent.act(state)
                played.append((list(map(float, state)), action))
                state, _, terminated, truncated, _ = game.step(action)
                over = terminated or truncated
        asked, same = _ask_repeatedly(agent, np.random.default_rng(20261216))
        moves = played + asked
        actions = [a for _, a in moves]
        for action, name in _NAMES.items():
            if action not in actions:
                only = sorted(set(actions))
                if len(only) == 1:
                    raise Fail(f"Your agent chose {only[0]} ({_NAMES[only[0]]}) every time in {len(moves)} moves: "
                               "a random agent picks each of the 3 actions by chance.")
                raise Fail(f"Your agent never chose {action} ({name}) in {len(moves)} moves: a random agent "
                           "picks each of the 3 actions (0, 1 and 2) by chance.")
        shares = {action: _share(a == action for a in actions) for action in _NAMES}
        if any(not 0.2 <= share <= 0.47 for share in shares.values()):
            action = max(shares, key=lambda a: abs(shares[a] - 1 / 3))  # the most lopsided one
            name, share = _NAMES[action], shares[action]
            raise Fail(f"Your agent chose {action} ({name}) {share:.0%} of the time in {len(moves)} moves: "
                       "a fair random choice between 3 actions gives each about 33%.")
        if same > 20:
            raise Fail(f"Asked 5 times about the same state, your agent gave the same answer every time for "
                       f"{same} of 40 states: it decides from the state, not by chance. A random agent picks "
                       "afresh, by chance, every time it is asked.")
        pushes = [(s, a) for s, a in moves if a != 1]
        for index, what in ((1, "the way the car was moving"), (0, "towards the side the car was on")):
            agree = _share((a == 2) == (s[index] > (0 if index == 1 else -0.5)) for s, a in pushes)
            if not 0.3 <= agree <= 0.7:
                raise Fail(f"Your agent pushed {what} {max(agree, 1 - agree):.0%} of the time: its choice depends "
                           f"on state[{index}]. A random agent ignores the state and picks by chance.")
        changes = _share(a != b for (_, a), (_, b) in zip(asked, asked[1:]))
        if changes < 0.5:
            raise Fail(f"Your agent kept repeating itself: it changed action after only {changes:.0%} of its moves, "
                       "where chance between 3 actions gives about 67%. Pick each move afresh, by chance.")
        return "Your random agent picks all 3 actions by chance, about equally often."


class RandomContinuous(Task):
    """Exercise 2: a random agent for MountainCarContinuous-v0: one number in [-1, 1], spread out, by chance."""

    name = "mountaincar.RandomContinuous"

    def run(self, student):
        agent = _agent(self, student, CONTINUOUS_ID, CONTINUOUS_CAR_ACTIONS)
        moves = []
        game = mountain_car(continuous=True, limit=int(self.params.get("steps", 150)))
        for seed in self.params.get("seeds", [0]):
            state, over = game.reset(seed=int(seed))[0], False
            while not over:
                action = agent.act(state)
                moves.append(float(action[0]))
                state, _, terminated, truncated, _ = game.step(np.asarray(action, dtype=np.float32))
                over = terminated or truncated
        asked, same = _ask_repeatedly(agent, np.random.default_rng(20261217))
        moves += [float(a[0]) for _, a in asked]
        count = len(moves)
        different = len(set(moves))
        if different == 1:
            raise Fail(f"Your agent chose [{moves[0]:g}] every time in {count} moves: a random agent picks a new "
                       "number by chance every time it is asked.")
        if different < count / 2:
            shown = ", ".join(f"{v:g}" for v in sorted(set(moves))[:5])
            raise Fail(f"Your agent used only {different} different numbers in {count} moves ({shown}"
                       f"{', ...' if different > 5 else ''}): a continuous action can be any decimal number from "
                       "-1.0 to 1.0, not just a few of them.")
        if min(moves) > -0.5:
            raise Fail(f"Your agent never pushed left hard: its smallest action in {count} moves was {min(moves):.2f}. "
                       "A random push should be any number from the lowest (-1.0) to the highest (1.0).")
        if max(moves) < 0.5:
            raise Fail(f"Your agent never pushed right hard: its largest action in {count} moves was {max(moves):.2f}. "
                       "A random push should be any number from the lowest (-1.0) to the highest (1.0).")
        for start in (-1.0, -0.5, 0.0, 0.5):
            share = _share(start <= v < start + 0.5 or (start == 0.5 and v == 1.0) for v in moves)
            if not 0.1 <= share <= 0.4:
                raise Fail(f"{share:.0%} of your agent's actions were between {start:g} and {start + 0.5:g}, where "
                           "an even spread from -1.0 to 1.0 gives about 25% there. Pick every number in the range "
                           "equally likely (random.uniform or rng.uniform does that).")
        if same > 20:
            raise Fail(f"Asked 5 times about the same state, your agent gave the same answer every time for "
                       f"{same} of 40 states: it decides from the state, not by chance.")
        return (f"Your continuous random agent gives one number from -1.0 to 1.0, spread out by chance "
                f"({different} different values in {count} moves).")


class SwingAgent(Task):
    """Exercise 3: a hand-written agent that reaches the flag in every seeded game of MountainCar-v0."""

    name = "mountaincar.SwingAgent"

    def run(self, student):
        agent = _agent(self, student, DISCRETE_ID, MOUNTAIN_CAR_ACTIONS)
        seeds = [int(s) for s in self.params.get("seeds", range(10))]
        if not seeds:
            raise Fail("This check needs at least one seed.")
        game = mountain_car()
        steps, missed = [], []
        for seed in seeds:
            state, over, furthest, reached = game.reset(seed=seed)[0], False, -1.2, False
            while not over:
                state, _, reached, truncated, _ = game.step(agent.act(state))
                furthest = max(furthest, float(state[0]))
                over = reached or truncated
            if reached:
                steps.append(game.steps)
            else:
                missed.append((seed, furthest))
        if missed:
            seed, furthest = missed[0]
            reached = len(seeds) - len(missed)
            message = (f"Your car reached the flag in {reached} of {len(seeds)} games. With seed {seed} it ran out of "
                       f"time after {MOUNTAIN_CAR_STEPS} steps; the furthest right it got was {furthest:.2f} (the flag "
                       f"is at {FLAG}).")
            raise Fail(f"{message} {self._diagnose(agent)}")
        return (f"Your car reached the flag in all {len(seeds)} games, in {np.mean(steps):.0f} steps on average "
                f"(fastest {min(steps)}, slowest {max(steps)}).")

    @staticmethod
    def _diagnose(agent) -> str:
        """Which usual mistake the failing agent makes, found by asking it about chosen states."""
        pairs = [(position, speed) for position in (-1.0, -0.7, -0.5, -0.3, 0.0, 0.3) for speed in (0.02, 0.005)]
        with_motion = against = same = 0
        actions = set()
        for position, speed in pairs:
            right, left = agent.act([position, speed]), agent.act([position, -speed])
            actions.update((right, left))
            same += right == left
            with_motion += (right == 2) + (left == 0)
            against += (right == 0) + (left == 2)
        if actions == {2}:
            return ("It only ever accelerated right: the engine is too weak to drive straight up the hill. "
                    "The car has to swing back and forth to build up speed.")
        if 0 not in actions:
            return ("It never accelerated left. Rolling left, up the other hill, is not wasted: the car comes back "
                    "down faster. Push the way the car is already moving, left as well as right.")
        if same == len(pairs):
            return ("Your agent chose the same push whether the car was rolling left or right: it decides by where "
                    "the car is, not by where it is going. Which number in the state says which way the car is "
                    "moving?")
        if against > with_motion:
            return ("Your agent often pushed against the way the car was rolling, which brakes it. Push the way "
                    "the car is already moving, as you would push a swing.")
        return ("Push the way the car is already moving, every step, so each swing is bigger than the last: "
                "which number in the state says which way it is moving, and what should the car do when it "
                "stands still?")


# -- the box function -----------------------------------------------------------------------------

# (value, low, high, boxes). The widths of the first cases are exact in binary, so every correct way
# of working it out agrees even on an edge between two boxes.
EXACT_CASES = [
    (0.0, 0.0, 10.0, 5), (1.9, 0.0, 10.0, 5), (2.0, 0.0, 10.0, 5), (5.5, 0.0, 10.0, 5), (9.99, 0.0, 10.0, 5),
    (10.0, 0.0, 10.0, 5),  # the top value itself: the last box
    (12.0, 0.0, 10.0, 5), (-3.0, 0.0, 10.0, 5),  # outside the range: the nearest end box
    (-1.0, -1.0, 1.0, 4), (-0.5, -1.0, 1.0, 4), (0.0, -1.0, 1.0, 4), (0.75, -1.0, 1.0, 4), (1.0, -1.0, 1.0, 4),
    (-1.2, -1.2, 0.6, 10), (-0.52, -1.2, 0.6, 10), (0.6, -1.2, 0.6, 10), (0.65, -1.2, 0.6, 10), (-1.3, -1.2, 0.6, 10),
    (0.035, -0.07, 0.07, 7), (-0.07, -0.07, 0.07, 7), (0.07, -0.07, 0.07, 7),
]
ONE_BOX = [(3.0, 0.0, 10.0, 1), (-2.0, 0.0, 10.0, 1)]  # one box holds everything; asked last


EXACT_SET = set(EXACT_CASES[:13])  # the cases whose arithmetic is exact in binary


def _place(value, low, high, boxes) -> float:
    return (value - low) / (high - low) * boxes


def right_boxes(value, low, high, boxes) -> set[int]:
    """The right box for one case; right on an edge whose arithmetic is not exact, either neighbour."""
    place = _place(value, low, high, boxes)
    choices, nearest = {math.floor(place)}, round(place)
    if (value, low, high, boxes) not in EXACT_SET and abs(place - nearest) < 1e-7:
        choices = {nearest - 1, nearest}
    return {min(max(c, 0), boxes - 1) for c in choices}


def _clear(case) -> bool:
    """Inside the range and well away from an edge, so every way of working it out agrees."""
    value, low, high, boxes = case
    place = _place(*case)
    return low <= value < high and (case in EXACT_SET or abs(place - round(place)) > 1e-6)


def random_cases(seed: int, count: int = 20) -> list[tuple]:
    rng = np.random.default_rng(seed)
    cases = []
    for _ in range(count):
        low = round(float(rng.uniform(-5, 5)), 2)
        high = round(low + float(rng.uniform(0.5, 10)), 2)
        boxes = int(rng.integers(2, 25))
        value = round(float(rng.uniform(low - 1, high + 1)), 3)
        cases.append((value, low, high, boxes))
    return cases


def _floor(value, low, high, boxes):
    return math.floor((value - low) / ((high - low) / boxes))


# The usual mistakes: (what to tell the student, the mistaken function).
MISTAKES = [
    ("the boxes are numbered from 0: the first box is box 0, the last is boxes - 1",
     lambda v, lo, hi, n: min(max(_floor(v, lo, hi, n), 0), n - 1) + 1),
    ("the width of one box is the whole range divided by the number of boxes, (high - low) / boxes",
     lambda v, lo, hi, n: min(max(math.floor((v - lo) / ((hi - lo) / (n - 1))), 0), n - 1) if n > 1 else 0),
    ("the width of one box is (high - low) / boxes: the range starts at low, not at 0",
     lambda v, lo, hi, n: min(max(math.floor((v - lo) / (hi / n)), 0), n - 1) if hi else 0),
    ("count from the bottom of the range: subtract low from the value first",
     lambda v, lo, hi, n: min(max(math.floor(v / ((hi - lo) / n)), 0), n - 1)),
    ("a box holds everything from its lower edge up to its upper edge: round down (int or math.floor), "
     "not to the nearest whole number",
     lambda v, lo, hi, n: min(max(round((v - lo) / ((hi - lo) / n)), 0), n - 1)),
]


class ToBox(Task):
    """Exercise 4: ``to_box(value, low, high, boxes)`` gives the box (0 to boxes - 1) that holds ``value``.

    Params: ``seed`` (random cases after the exact ones), ``cases`` (more ``[value, low, high, boxes]``).
    """

    name = "mountaincar.ToBox"

    def run(self, student):
        cases = list(EXACT_CASES) + [tuple(c) for c in self.params.get("cases", [])]
        cases += random_cases(int(self.params.get("seed", 0)))
        self._judge(student, cases)
        self._judge(student, ONE_BOX)  # last: a width of (high - low) / (boxes - 1) divides by 0 here
        return "to_box puts every value in the right box, the edges and values outside the range too."

    def _judge(self, student, cases):
        answers = [self._ask(student, *case) for case in cases]
        wrong = [(case, got) for case, got in zip(cases, answers) if got not in right_boxes(*case)]
        if not wrong:
            return
        inside_right = all(got in right_boxes(*c) for c, got in zip(cases, answers) if _clear(c))
        at_top = [(c, got) for c, got in wrong if c[0] >= c[2] and got == c[3]]
        unclipped = [(c, got) for c, got in wrong if not c[1] <= c[0] <= c[2] and not 0 <= got < c[3]]
        if inside_right and len(at_top) == len(wrong):  # off by one at the top only
            (value, low, high, boxes), got = min(at_top, key=lambda pair: pair[0][0] != pair[0][2])
        elif inside_right and unclipped:
            (value, low, high, boxes), got = unclipped[0]
        else:
            (value, low, high, boxes), got = wrong[0]
        call = f"to_box({value}, {low}, {high}, {boxes})"
        expected = " or ".join(str(r) for r in sorted(right_boxes(value, low, high, boxes)))
        raise Fail(f"{call} should give {expected}, but gave {got}: "
                   f"{self._why(cases, answers, wrong, value, low, high, boxes, got)}.")

    @staticmethod
    def _ask(student, value, low, high, boxes):
        call = f"to_box({value}, {low}, {high}, {boxes})"
        got = student.call("to_box", value, low, high, boxes, label=call)
        if got is None:
            raise Fail(f"{call} gave None: your function worked out a box but did not `return` it.")
        if type(got) is float and math.isfinite(got) and got == int(got):
            raise Fail(f"{call} gave {got!r}, a decimal number. A box number is a whole number: "
                       "turn it into one with int(...).")
        if type(got) is not int:
            shown = "True/False" if type(got) is bool else f"{got!r}"
            raise Fail(f"{call} gave {shown}, but it should give one whole number: the number of the box.")
        return got

    @staticmethod
    def _why(cases, answers, wrong, value, low, high, boxes, got) -> str:
        inside = [(c, a) for c, a in zip(cases, answers) if _clear(c)]
        top_too = any(c[0] == c[2] for c, _ in wrong)
        if value >= high and got == boxes and all(a in right_boxes(*c) for c, a in inside):
            what = f"the top value {high:g} itself" if value == high else f"{value:g}, above the top value {high:g},"
            return (f"{what} belongs in the last box, {boxes - 1}: the boxes are numbered 0 to {boxes - 1}, so "
                    f"there is no box {boxes}")
        if not low <= value <= high and (got < 0 or got >= boxes) and all(a in right_boxes(*c) for c, a in inside):
            where = "below" if value < low else "above"
            end = "first box, 0" if value < low else f"last box, {boxes - 1}"
            return (f"{value:g} is {where} the range {low:g} to {high:g}, so it goes in the {end}. Clip the box "
                    f"number so it is never below 0 or above boxes - 1 (min and max do that)"
                    + (", and the top value itself belongs in the last box too" if top_too else ""))
        for advice, mistake in MISTAKES:
            if all(a == mistake(*c) for c, a in inside):
                return advice
        return (f"box 0 starts at low, and each box is (high - low) / boxes wide; the top value and values "
                f"above the range go in the last box ({boxes - 1}), values below it in box 0")
