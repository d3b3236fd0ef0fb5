"""The student's agent as the judge sees it: one probe for every lesson whose answer is an agent.

The agent lives in the student's kernel; the judge holds a :class:`~judge.toolkit.Handle` to it
and asks it things through :class:`Agent`: which action in a state (the state converted for the
game, the answer checked against the game's actions in the words of
:func:`helpers.spaces.action_problem`), train on an experience, read or set an attribute, call a
method or one of the lesson's kernel-side adapters. A lesson supplies only what is special to it:
the game, how a state crosses, the words for its actions. Crashes and unfinished code are never
caught here: the judge's session words them (:mod:`judge.verdicts`), each call with its label::

    agent = Agent.made_with_game(task, student, "CartPole-v1", actions=Actions(Discrete(2), NAMES),
                                 refused="Your agent chose an action CartPole does not accept: {problem}")
    agent.act(state)          # get_action(state), checked
    agent.get("epsilon")      # agent.epsilon

An agent class that takes the lesson's settings as keywords (the Q-learning lessons) is made with
:meth:`Agent.made_with_settings`.
"""

from __future__ import annotations

import numpy as np
from gymnasium.spaces import Discrete

from helpers.spaces import action_problem, describe_box, describe_discrete
from judge.toolkit import Fail, Handle, NotDone, StudentError, Task, close, shown


def float32_state(state):
    """A game's state as the student's code gets it from Gymnasium: a float32 array."""
    return np.asarray(state, dtype=np.float32)


class Actions:
    """The actions a game accepts (a Gymnasium space) and the plain words for any other answer.

    ``wants`` is what the game wants, for an object the agent gave back (by default the space's
    description); ``who`` names the agent in those words; ``other(action)`` may name a problem
    first; ``fallback(action)`` words an answer the space accepts but the game does not use.
    """

    def __init__(self, space, names: dict | None = None, *, wants: str = "", who: str = "your agent",
                 other=None, fallback=None):
        self.space, self.names, self.who = space, dict(names or {}), who
        self.wants, self.other, self.fallback = wants, other, fallback

    def problem(self, action) -> str | None:
        """What is wrong with ``action`` for this game, in plain words, or None."""
        if self.names and type(action) is int and action in self.names:
            return None
        if isinstance(action, Handle):
            return f"{self.who} returned a {action.type_name} object, but this game wants {self._wants()}."
        if self.other is not None:
            problem = self.other(action)
            if problem:
                return problem
        problem = action_problem(action, self.space, self.names or None)
        if problem is None and self.fallback is not None:
            return self.fallback(action)
        return problem

    def _wants(self) -> str:
        if self.wants:
            return self.wants
        if isinstance(self.space, Discrete):
            return describe_discrete(self.space, self.names)
        return describe_box(self.space)


def _takes_the_game(error) -> str:
    if error.kind == "TypeError" and ("argument" in error.message or "not callable" in error.message):
        return "Its __init__ should take one argument besides self: the environment."
    return ""


class Agent:
    """One of the student's agents, in their kernel, asked through ``student``.

    ``actions`` and ``refused`` (with ``{problem}``) check every action :meth:`act` gets; a lesson
    whose actions need other words gives ``check(action, state)`` instead, which returns the
    action or raises :class:`~judge.toolkit.Fail`. ``via`` names a kernel-side adapter that asks
    the agent (``adapter(agent, state)``), else ``get_action`` is called; ``state`` converts a
    state for the kernel, and ``label`` (which may hold ``{state}``) names the call in a crash.
    """

    def __init__(self, student, handle: Handle, *, actions: Actions | None = None, refused: str = "",
                 check=None, via: str | None = None, state=float32_state, label: str = "get_action"):
        self.student, self.handle = student, handle
        self.actions, self.refused, self._check = actions, refused, check
        self.via, self.state, self.label = via, state, label

    # -- making one -------------------------------------------------------------------------------
    @classmethod
    def made_with_game(cls, task: Task, student, env_id: str, **options) -> "Agent":
        """``agent_class(env)`` with a game of its own (never the one the judge scores it on)."""
        name = str(task.params.get("agent_name") or "your class")
        env = student.make_env(env_id)
        handle = student.call("agent_class", env, label=f"{name}(env)", hint=_takes_the_game)
        if not isinstance(handle, Handle):
            raise Fail(f"{name}(env) should make an agent object, but it gave {handle!r}.")
        agent = cls(student, handle, **options)
        agent.require_method("get_action", f"{name} has no get_action(state) method.")
        return agent

    @classmethod
    def made_with_settings(cls, student, settings: dict, *, parameters, example: str, name: str = "",
                           callable_hint: bool = True, **options) -> "Agent":
        """``agent_class(**settings)``; ``example`` is the checker's call the words use (``check_x(MyAgent)``),
        ``name`` the class's name (the test cell's ``agent_name``), which names the call in a crash.

        A crash says what the usual mistakes mean: the class's __init__ does not take the lesson's
        keywords (``parameters``), or (with ``callable_hint``) the test was given an agent, not its class.
        """
        def hint(error) -> str:
            if error.kind != "TypeError":
                return ""
            if callable_hint and "not callable" in error.message:
                return f"Give the class itself, e.g. {example} without brackets, not an agent made from it."
            if "argument" in error.message or "positional" in error.message:
                return (f"Your agent class must accept the keyword arguments {', '.join(parameters)}: keep the "
                        "__init__ line as the exercise gives it.")
            return ""

        label = f"{name}(...)" if name else "Making your agent"
        handle = student.call("agent_class", label=label, hint=hint, **settings)
        if not isinstance(handle, Handle):
            raise Fail(f"Give the class itself, e.g. {example} without brackets.")
        return cls(student, handle, **options)

    def require_method(self, name: str, missing: str) -> None:
        """Fail with ``missing`` unless the agent has a method ``name``."""
        try:
            self.student.get_attr(self.handle, name)
        except StudentError:  # an agent without the method is a wrong answer, not a crash
            raise Fail(missing) from None

    # -- asking it --------------------------------------------------------------------------------
    def act(self, state):
        """The agent's action in ``state``, checked."""
        converted = self.state(state)
        label = self.label.format(state=state) if "{state}" in self.label else self.label
        if self.via is not None:
            action = self.student.call(self.via, self.handle, converted, label=label)
        else:
            action = self.student.call_method(self.handle, "get_action", converted, label=label)
        return self.check(action, state)

    def check(self, action, state=None):
        if self._check is not None:
            return self._check(action, state)
        problem = self.actions.problem(action) if self.actions is not None else None
        if problem is not None:
            raise Fail(self.refused.format(problem=problem))
        return action

    def get(self, name: str):
        return self.student.get_attr(self.handle, name, label=f"Reading agent.{name}")

    def set(self, name: str, value) -> None:
        self.student.set_attr(self.handle, name, value, label=f"Setting agent.{name}")

    def method(self, name: str, *args, label: str | None = None, hint=None):
        """``agent.name(*args)``."""
        return self.student.call_method(self.handle, name, *args, label=label or f"{name}()", hint=hint)

    def adapter(self, name: str, *args, label: str | None = None, hint=None):
        """The lesson's kernel-side adapter ``name(agent, *args)`` (it turns tables and experiences into plain data)."""
        return self.student.call(name, self.handle, *args, label=label or name, hint=hint)

    def train_on_observations(self, step, hint=None) -> None:
        """``train(experience)`` through the ``train`` adapter, the two observations as float32 arrays."""
        state, action, next_state, reward, terminated = step
        self.adapter("train", [float32_state(state), action, float32_state(next_state), reward, terminated],
                     label="train(experience)", hint=hint)

    def epsilon(self) -> float:
        value = self.get("epsilon")
        if type(value) not in (int, float):
            raise Fail(f"agent.epsilon is {shown(value)}, but it should be a number (the chance of a random move).")
        return float(value)


def trained_agent_info(student, exercise: str, exercises: str, class_name: str) -> dict:
    """What the kernel's ``info`` adapter says of the trained ``agent``: not done while there is none
    (``exercises`` names what to finish first), a wrong answer if another class made it."""
    info = student.call("info", label="Reading your agent")
    if info is None:
        raise NotDone(f"{exercise} isn't done yet: there is no trained agent (`agent` is None). Finish {exercises}, "
                      "run their cells, then the training cell above (it makes `agent` and trains it), then this "
                      "test.")
    if not info.get("is_instance"):
        raise Fail(f"`agent` should be the agent the training cell made from your {class_name} class. "
                   "Run the training cell again, then this test.")
    return info


# -- what every Q-learning agent is asked -----------------------------------------------------------

# The not-done words of an agent that uses the lesson's earlier exercises.
USES_EARLIER_EXERCISES = ("{exercise} isn't done yet: your agent (or a function it uses from Exercises 1 to 3) "
                          "still says `raise NotImplementedError()`. Finish it, run its cell, then run this test "
                          "again.")
EXPLORES = ("With epsilon 1 your agent always chose the same action: it never explores. get_action should use "
            "self.epsilon with your epsilon_greedy.")
SAME_SEED = ("Two agents made with the same seed chose different moves. Make the agent's random generator from its "
             "seed (self.rng = np.random.default_rng(seed)) and give it to epsilon_greedy.")
SEED_IGNORED = ("Agents made with seeds {seed} and {other} chose exactly the same moves: your agent ignores its seed. "
                "Make its random generator with np.random.default_rng(seed).")


NOTHING_LEARNED = ("After agent.train(experience) the q-table is still all zeros: train should turn both "
                   "observations into rows with state_of and call q_update(self.q, ...).")
GET_ACTION_CHANGED_EPSILON = "Calling get_action changed epsilon. Epsilon shrinks once per game, in reduce_greediness."


def check_first_step(agent: Agent, q, cell, lr: float, epsilon: float) -> None:
    """After one step with reward -1 from a new table, ``q[cell]`` is ``-lr`` and epsilon has not changed."""
    if not close(float(q[cell]), -lr):
        raise Fail(f"After one step with reward -1 from a new table (learning_rate={lr}), q[{cell[0]}, {cell[1]}] "
                   f"should be {-lr}, but it is {shown(float(q[cell]))}. train should call q_update with "
                   "self.learning_rate and self.discount, and the rows of both observations.")
    if not close(agent.epsilon(), epsilon):
        raise Fail("Calling train changed epsilon. Epsilon shrinks once per game, in reduce_greediness.")


def first_not_followed(agent: Agent, train, cases, actions):
    """At epsilon 0, teach the agent each case's best action (after a last step with reward -1 the
    others look worse) and ask it: the first ``(state, best, chose)`` where it did not follow its
    table, else None (and get_action must have left epsilon at 0). ``cases`` yields ``(state, best)``."""
    agent.set("epsilon", 0.0)
    for state, best in cases:
        for other in set(actions) - {best}:
            train((state, other, state, -1.0, True))
        chose = agent.act(state)
        if chose != best:
            return state, best, chose
    if agent.epsilon() != 0:
        raise Fail(GET_ACTION_CHANGED_EPSILON)
    return None


def check_greediness(agent: Agent, state, decay: float, explores: str = EXPLORES) -> None:
    """At epsilon 1 the agent explores (``explores``: what to say if it never does), get_action leaves
    epsilon alone, and one reduce_greediness() multiplies it by ``decay``."""
    agent.set("epsilon", 1.0)
    if len({agent.act(state) for _ in range(60)}) <= 1:
        raise Fail(explores)
    if not close(agent.epsilon(), 1.0):
        raise Fail(GET_ACTION_CHANGED_EPSILON)
    agent.method("reduce_greediness")
    if not close(agent.epsilon(), decay):
        raise Fail(f"After one reduce_greediness(), epsilon should go from 1.0 to {decay}, but it is "
                   f"{shown(agent.epsilon())}. Use decay_epsilon with self.epsilon_decay and self.epsilon_min.")


def check_seeded(moves, seed: int, other: int, same: str = SAME_SEED, ignored: str = SEED_IGNORED) -> None:
    """``moves(seed)`` (the moves of a new agent made with ``seed``) repeat with its seed and change with another.

    ``ignored`` may name the seeds as ``{seed}`` and ``{other}``.
    """
    if moves(seed) != moves(seed):
        raise Fail(same)
    if moves(seed) == moves(other):
        raise Fail(ignored.format(seed=seed, other=other))


__all__ = ["EXPLORES", "GET_ACTION_CHANGED_EPSILON", "NOTHING_LEARNED", "SAME_SEED", "SEED_IGNORED",
           "USES_EARLIER_EXERCISES", "Actions", "Agent", "check_first_step", "check_greediness", "check_seeded",
           "first_not_followed", "float32_state", "trained_agent_info"]
