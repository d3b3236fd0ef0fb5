"""The Q update, checked on any game's table: lesson 7's ``q_update`` on FrozenLake, Mountain Car, Lunar Lander.

A lesson gives its cases (a table, a step, the learning rate and discount, the right new value)
and the shape of its table; :class:`QUpdateCheck` asks the student's ``q_update`` about each and,
when an answer is wrong, finds which usual mistake (a whole wrong formula) gives exactly the
student's answers.
"""

from __future__ import annotations

import functools

import numpy as np

from judge.toolkit import Fail, Task, close, shown


def look_ahead(q, step, gamma, of=np.max) -> float:
    """What the update moves towards; nothing is added after the last step of a game."""
    state, action, next_state, reward, terminated = step
    return reward + (0.0 if terminated else gamma * float(of(q[next_state])))


def expected_update(q, step, lr, gamma) -> float:
    # A weighted average of the old value and the look-ahead, the weight being the learning rate.
    return float(np.average([q[step[0], step[1]], look_ahead(q, step, gamma)], weights=[1 - lr, lr]))


def update_mistakes(q, step, lr, gamma, place: str = "square") -> dict[str, float]:
    """What the new q[state, action] would be after each usual mistake (each a whole wrong formula).

    ``place`` is what the lesson calls the state a row stands for ("square" on the lake).
    """
    state, action, next_state, reward, terminated = step
    old, best_next = float(q[state, action]), float(np.max(q[next_state]))
    aim = look_ahead(q, step, gamma)

    def towards(value):
        return old + lr * (value - old)

    return {
        "it forgot the learning rate: it jumped all the way to the target instead of moving a small step "
        "(multiply the difference by learning_rate)": aim,
        "it forgot to start from the old value: the new value is Q(s,a) + learning_rate * (...), "
        "so add the step to q[state, action]": lr * (aim - old),
        "it moved the wrong way: add learning_rate * (target - Q(s,a)), don't subtract it": old - lr * (aim - old),
        "it forgot to subtract the old value inside the brackets: the step is "
        "learning_rate * (target - Q(s,a))": old + lr * aim,
        "it swapped the learning rate and the discount": old + gamma * (look_ahead(q, step, lr) - old),
        "it looked ahead at a terminal step: when terminated is True the game is over, "
        "so the target is just the reward (nothing is added from the next state)":
            towards(reward + gamma * best_next),
        "it never looks ahead: when terminated is False the game goes on, so the target is "
        f"reward + discount * (best value in the next {place}), even when the time limit cut the game":
            towards(reward),
        "it used min instead of max: the agent expects to take its BEST move next, "
        "so look ahead with np.max(q[next_state])": towards(look_ahead(q, step, gamma, np.min)),
        f"it used the average of the next {place}'s values instead of the best one (np.max)":
            towards(look_ahead(q, step, gamma, np.mean)),
        "it forgot the discount: multiply the best next value by discount": towards(look_ahead(q, step, 1.0)),
        f"it looked ahead at the same action in the next {place}, q[next_state, action]; "
        "use the best action there, np.max(q[next_state])":
            towards(reward + (0.0 if terminated else gamma * float(q[next_state, action]))),
    }


def which_mistake(results, mistakes_of) -> str | None:
    """The first mistake whose formula gives exactly the student's answers in every case."""
    names = list(mistakes_of(*results[0][0]))
    for index, name in enumerate(names):
        values = [float(list(mistakes_of(*case).values())[index]) for case, _ in results]
        if all(close(got, v) for (_, got), v in zip(results, values)):
            return name
    return None


def random_cases(rng, count: int, name: str, table, step_of, discounts) -> list[tuple]:
    """``count`` random cases: a table from ``table(rng)``, two different rows of it, the step
    ``step_of(rng, state, next_state)``, a learning rate from 0.05 to 0.9 and a discount from ``discounts``."""
    cases = []
    for _ in range(count):
        q = table(rng)
        state, next_state = (int(s) for s in rng.choice(len(q), size=2, replace=False))
        step = step_of(rng, state, next_state)
        lr, gamma = round(float(rng.uniform(0.05, 0.9)), 2), round(float(rng.uniform(*discounts)), 2)
        cases.append((name, q, step, lr, gamma, expected_update(q, step, lr, gamma)))
    return cases


def describe_case(name, q, step, lr, gamma, place: str = "square") -> str:
    state, action, next_state, reward, terminated = step
    return (f"In {name}: q[{state}, {action}] was {shown(float(q[state, action]))}, reward={shown(reward)}, "
            f"terminated={terminated}, the next {place}'s values were {np.round(q[next_state], 4).tolist()}, "
            f"learning_rate={lr}, discount={gamma}.")


def _table(value, shape=(16, 4)):
    """A plain nested list as a float array of ``shape``, or None."""
    try:
        table = np.array(value, dtype=float)
    except (TypeError, ValueError):
        return None
    return table if table.shape == shape else None


class QUpdateCheck(Task):
    """``q_update(q, experience, learning_rate, discount)`` changes ``q[state, action]`` in place.

    A lesson sets ``shape`` (its q-table), ``place`` (what it calls the state a row stands for) and
    ``cases(seed, count)``: (description, q-table, (state, action, next_state, reward, terminated),
    learning rate, discount, the right new q[state, action]) for each case, ``count`` of them random.
    Params: ``seed`` and ``cases`` (how many random cases after the fixed ones).
    """

    shape = (16, 4)
    place = "state"
    cases = None

    def run(self, student):
        all_cases = self.cases(int(self.params.get("seed", 0)), int(self.params.get("cases", 20)))
        results, unchanged = [], []
        for name, q_before, step, lr, gamma, expected in all_cases:
            state, action = step[0], step[1]
            answer = student.call("q_update", q_before.tolist(), list(step), lr, gamma, label="Your q_update")
            q = _table(answer.get("table") if isinstance(answer, dict) else None, self.shape)
            if q is None:
                raise Fail("Your q_update changed the table it was given into something that is not a "
                           f"{self.shape[0]} x {self.shape[1]} table of numbers. Only change q[state, action].")
            case = describe_case(name, q_before, step, lr, gamma, self.place)
            changed = np.argwhere(~np.isclose(q, q_before, rtol=0, atol=1e-12))
            if len(changed) == 0 and not close(expected, float(q_before[state, action])):
                unchanged.append((case, answer.get("returned"), expected))
            others = [tuple(int(i) for i in cell) for cell in changed if tuple(cell) != (state, action)]
            if others:
                raise Fail(f"{case} Your q_update also changed q{list(others[0])}, but only q[{state}, {action}] "
                           f"(the {self.place} and move just played) should change.")
            results.append(((q_before, step, lr, gamma), float(q[state, action])))
        should_change = sum(not close(c[-1], float(c[1][c[2][0], c[2][1]])) for c in all_cases)
        if unchanged and len(unchanged) == should_change:
            case, returned, expected = unchanged[0]  # it never writes into the table
            if close(returned, expected):
                hint = ("it worked out the right new value but never stored it: "
                        "write it into the table with q[state, action] = ... (or +=).")
            elif isinstance(returned, dict) and returned.get("array_shape") == list(self.shape):
                hint = ("it returned a new table instead of changing the one it was given. Change q[state, action] "
                        "directly (no copy), so the agent's own table learns.")
            else:
                hint = "the table did not change at all. Change q[state, action] directly, e.g. q[state, action] += ..."
            raise Fail(f"{case} Your q_update left the table unchanged: {hint}")
        wrong = [i for i, ((_, got), c) in enumerate(zip(results, all_cases)) if not close(got, c[-1])]
        if wrong:
            (q_before, step, lr, gamma), got = results[wrong[0]]
            state, action = step[0], step[1]
            case = describe_case(all_cases[wrong[0]][0], q_before, step, lr, gamma, self.place)
            expected = all_cases[wrong[0]][-1]
            mistake = which_mistake(results, functools.partial(update_mistakes, place=self.place))
            if mistake:
                raise Fail(f"{case} The new q[{state}, {action}] should be {shown(expected)}, "
                           f"but your q_update made it {shown(got)}: {mistake}.")
            raise Fail(f"{case} The new q[{state}, {action}] should be {shown(expected)}, but your q_update "
                       f"made it {shown(got)}. Compare your code with the formula "
                       "Q(s,a) + learning_rate * (reward + discount * max Q(s',a') - Q(s,a)).")
        return (f"q_update is right in all {len(all_cases)} cases, including the last step of a game and a "
                "time-limit cut.")


# --------------------------------------------------------------------------------------------
# Exercise 2: epsilon-greedy
