"""Lesson 10's checks as the judge runs them: the board's row number, legal moves, the agent, its games.

The boards, steps and expected answers are made here; the student's kernel is only asked what
its code returns (through :mod:`helpers.checks.tictactoe_q`). The trained agent's games are
played here too, against the random player, out of the agent's reach.
"""

from __future__ import annotations

import numpy as np

from helpers.checks.qlearning import AGENT_PARAMETERS
from helpers.checks.tictactoe_q import AGENT_SETTINGS, ROWS
from judge.agents import Agent
from judge.toolkit import Fail, Task, close, shown
from helpers.envs.tictactoe import SWAP_MARKS, TicTacToeEnv, board_index

# Exercise 4: what a trained agent must reach, moving first, against the random player (how often
# a correct one misses it: benchmarks/README.md, "Lesson 10").
MIN_WINS, MAX_LOSSES = 0.90, 0.03


def _picture(board) -> str:
    """A board in one line, as the lesson writes it: [1, 0, 2, ...]."""
    return str([int(c) for c in board])


def _random_board(rng) -> list[int]:
    """A board that can happen in a game: as many marks of each player, or one more of player 1."""
    marks = int(rng.integers(0, 9))
    cells = rng.permutation(9)[:marks]
    board = [0] * 9
    for turn, cell in enumerate(cells):
        board[int(cell)] = 1 + turn % 2
    return board


# --------------------------------------------------------------------------------------------
# Exercise 1: a board as a row number
# --------------------------------------------------------------------------------------------

_KEY_CASES = [
    ("the empty board", [0] * 9),
    ("your mark in square 0 only", [1, 0, 0, 0, 0, 0, 0, 0, 0]),
    ("the opponent's mark in square 0 only", [2, 0, 0, 0, 0, 0, 0, 0, 0]),
    ("your mark in square 1 only", [0, 1, 0, 0, 0, 0, 0, 0, 0]),
    ("your mark in square 8 only", [0, 0, 0, 0, 0, 0, 0, 0, 1]),
    ("the lesson's example", [1, 1, 0, 2, 2, 0, 0, 0, 0]),
    ("a full board", [2] * 9),
]


def _key_mistakes(board) -> dict[str, int]:
    cells = np.array(board)
    return {
        "it read the squares the wrong way round: square 0 is the LOWEST digit (worth 1), square 8 the highest "
        "(worth 3 ** 8)": int(sum(int(c) * 3 ** (8 - i) for i, c in enumerate(cells))),
        "it counted in base 10: each square is worth 3 times the one before it (1, 3, 9, 27, ...), "
        "not 10 times": int(sum(int(c) * 10 ** i for i, c in enumerate(cells))),
        "it swapped the two players: the board's own numbers (1 for your mark, 2 for the opponent's) are the "
        "digits, so don't change them": board_index(SWAP_MARKS[cells]),
        "it only added up the squares: multiply each square by its place value 3 ** square first":
            int(cells.sum()),
        "it used 2 as the base: each square has 3 possible values (0, 1, 2), so the base is 3":
            int(sum(int(c) * 2 ** i for i, c in enumerate(cells))),
    }


class BoardKey(Task):
    """Exercise 1: ``board_key(board)`` is the board's number in base 3 (0 to 19682). Params: seed, cases."""

    name = "tictactoe_q.BoardKey"

    def run(self, student):
        rng = np.random.default_rng(int(self.params.get("seed", 0)))
        cases = list(_KEY_CASES) + [("a board from a game", _random_board(rng))
                                    for _ in range(int(self.params.get("cases", 20)))]
        answers = []
        for name, board in cases:
            got = student.call("board_key", board, label=f"board_key({_picture(board)})")
            expected = board_index(board)
            if type(got) is not int:
                if isinstance(got, float) and got == expected:
                    raise Fail(f"board_key({_picture(board)}) gave {got}, a decimal number. A row number is a whole "
                               "number: use int(...) or whole-number maths (no /).")
                raise Fail(f"board_key({_picture(board)}) ({name}) gave {shown(got)}, but it should give one whole "
                           "number from 0 to 19682." + (" Did you forget to `return` it?" if got is None else ""))
            answers.append((board, got))
            if got != expected:
                mistake = next((words for words, value in _key_mistakes(board).items()
                                if all(g == _key_mistakes(b)[words] for b, g in answers) and value == got), None)
                raise Fail(f"board_key({_picture(board)}) ({name}) should be {expected}, but your function gave "
                           f"{got}" + (f": {mistake}." if mistake else
                                       ". Add up square × 3 ** (its number) over the 9 squares."))
        return f"board_key gives the right row number for all {len(cases)} boards."


# --------------------------------------------------------------------------------------------
# Exercise 2: the legal moves
# --------------------------------------------------------------------------------------------

class LegalActions(Task):
    """Exercise 2: ``legal_actions(mask)`` lists the squares whose mask is 1, smallest first. Params: seed."""

    name = "tictactoe_q.LegalActions"

    def run(self, student):
        rng = np.random.default_rng(int(self.params.get("seed", 0)))
        masks = [[1] * 9, [0, 1, 0, 0, 1, 0, 0, 0, 1], [0] * 8 + [1], [1] + [0] * 8, [1, 1, 0, 1, 0, 1, 1, 0, 1]]
        masks += [[int(c == 0) for c in _random_board(rng)] for _ in range(12)]
        for mask in masks:
            expected = [i for i, m in enumerate(mask) if m == 1]
            call = f"legal_actions({mask})"
            answer = student.call("legal_actions", mask, label=call)
            if answer.get("changed"):
                raise Fail(f"{call} changed the mask it was given. It should only read it.")
            got = answer.get("actions")
            if not isinstance(got, list):
                raise Fail(f"{call} gave {shown(got)}, but it should give a list of square numbers, like {expected}."
                           + (" Did you forget to `return` it?" if got is None else ""))
            if any(type(v) is not int for v in got):
                raise Fail(f"{call} gave {got}, but every move is a whole number from 0 to 8.")
            if got == expected:
                continue
            if got == list(mask):
                raise Fail(f"{call} gave the mask itself back. It should give the NUMBERS of the squares where the "
                           f"mask is 1: {expected} (np.flatnonzero(mask) finds them).")
            if got == [i for i, m in enumerate(mask) if m == 0]:
                raise Fail(f"{call} gave {got}, the TAKEN squares. A 1 in the mask means the square is empty "
                           f"(a legal move): the answer is {expected}.")
            if got == [i + 1 for i in expected]:
                raise Fail(f"{call} gave {got}, each one too big: squares are numbered from 0, not 1.")
            if sorted(got) == expected:
                raise Fail(f"{call} gave {got}; give the squares smallest first: {expected}.")
            raise Fail(f"{call} should give {expected} (the squares where the mask is 1), but gave {got}.")
        return f"legal_actions finds the empty squares in all {len(masks)} masks."


# --------------------------------------------------------------------------------------------
# Exercise 3: the agent class
# --------------------------------------------------------------------------------------------

# A board with X (mine) and O (theirs); seen by the player to move, who holds the 1s.
_S = [1, 2, 0,
      0, 1, 0,
      2, 0, 0]
_NEXT = [1, 2, 1,
         0, 1, 0,
         2, 2, 0]  # after my move in square 2 and the opponent's in square 7


def _swap(board) -> list[int]:
    return [int(c) for c in SWAP_MARKS[np.array(board)]]


def _move(got, board) -> int:
    if type(got) is not int or not 0 <= got <= 8:
        raise Fail(f"On the board {_picture(board)} your agent's get_action returned {shown(got)}, but a move "
                   "is a whole number from 0 to 8." + (" Did you forget to `return` it?" if got is None else ""))
    return got


def _new_agent(student, settings, name) -> Agent:
    return Agent.made_with_settings(student, settings, parameters=AGENT_PARAMETERS, name=name, check=_move,
                                    via="action", example="check_agent_class(TicTacToeAgent)", state=list,
                                    label="get_action({state})")


def _row(agent: Agent, board) -> np.ndarray:
    return np.array(agent.adapter("row", board_index(board), label="Reading agent.q"), dtype=float)


def _set_row(agent: Agent, board, values) -> None:
    agent.adapter("set_row", board_index(board), [float(v) for v in values], label="Writing agent.q")


class AgentClass(Task):
    """Exercise 3: the Q-learning agent class for tic-tac-toe, on exact boards and steps. Params: seed."""

    name = "tictactoe_q.AgentClass"
    not_done = ("{exercise} isn't done yet: your agent (or board_key or legal_actions, which it uses) still "
                "says `raise NotImplementedError()`. Finish it, run its cell, then run this test again.")
    crash_hint = {"AttributeError": "Keep the class as the exercise gives it."}

    def run(self, student):
        seed = int(self.params.get("seed", 0))
        settings = dict(AGENT_SETTINGS)

        def new(agent_seed=seed, **changes):
            return _new_agent(student, {**settings, "seed": agent_seed, **changes}, self.params.get("agent_name"))

        agent = new()
        _check_new_agent(agent, settings)
        rng = np.random.default_rng(seed)
        _check_update(agent, rng, settings)
        _check_last_step(agent, settings)
        _check_greedy_choice(agent, rng)
        _check_new_agent_choices(new())
        _check_reduce_greediness(new(), settings)
        _check_seed(new, seed)
        return ("Your agent keeps one row per board, learns with the Q update (looking ahead only at legal moves, "
                "and not at all after the last move), and only ever plays empty squares.")


def _check_new_agent(agent: Agent, settings) -> None:
    """A new agent: a table of zeros with one row per board, and the epsilon it was made with."""
    shape = agent.adapter("table_shape", label="Reading agent.q")
    if shape != [ROWS, 9]:
        raise Fail(f"agent.q is {shown(shape) if isinstance(shape, dict) else tuple(shape)}, but it should be a "
                   f"numpy table with one row per board and one column per square: np.zeros((3 ** 9, 9)).")
    if agent.adapter("nonzero", label="Reading agent.q"):
        raise Fail("A new agent's q-table should be all zeros (it knows nothing yet), but it isn't.")
    if not close(agent.get("epsilon"), settings["epsilon"]):
        raise Fail("A new agent's epsilon should be the epsilon it was made with: self.epsilon = epsilon.")


def _check_update(agent: Agent, rng, settings) -> None:
    """The update, at a step that goes on: it looks ahead at the best LEGAL move of the next board."""
    lr, gamma = settings["learning_rate"], settings["discount"]
    old = round(float(rng.uniform(-3, 3)), 2)
    start = np.zeros(9)
    start[2] = old
    _set_row(agent, _S, start)
    ahead = np.round(rng.uniform(-5, 5, size=9), 2)
    ahead[[0, 1, 2, 4, 6, 7]] = 40.0  # taken squares: never playable, so never the best move
    legal_next = [3, 5, 8]
    _set_row(agent, _NEXT, ahead)
    _set_row(agent, _swap(_NEXT), [7.0] * 9)  # so that a table keyed from the wrong side changes too
    agent.adapter("train", _S, 2, _NEXT, 0.0, False)
    best_ahead = float(np.max(ahead[legal_next]))
    expected = old + lr * (gamma * best_ahead - old)
    got_row = _row(agent, _S)
    swapped_row = _row(agent, _swap(_S))
    where = (f"After a step that goes on (board {_picture(_S)}, move 2, reward 0, terminated=False), with "
             f"q-values {ahead[legal_next].tolist()} for the empty squares 3, 5, 8 of the next board "
             f"{_picture(_NEXT)} and {old} for the move played, learning_rate={lr}, discount={gamma}")
    if np.any(swapped_row != 0):
        raise Fail(f"{where}, your agent changed the row of the board {_picture(_swap(_S))}: it swapped 1 and 2. "
                   "The state already shows the board from your agent's side (1 is its own mark): use "
                   "board_key(state) as it is.")
    if close(float(got_row[2]), old + lr * (gamma * 40.0 - old)):
        raise Fail(f"{where}, q[2] became {got_row[2]:.4g}: it looked ahead at a TAKEN square (value 40). "
                   "Look ahead only at the legal moves of the next board: the largest of "
                   "q[next key][legal_actions(next_state == 0)].")
    if not close(float(got_row[2]), expected):
        hint = _update_hint(float(got_row[2]), old, best_ahead, lr, gamma)
        raise Fail(f"{where}, q[2] should become {expected:.4g}, but it is {got_row[2]:.4g}.{hint}")
    if np.any(np.delete(got_row, 2) != 0) or _row(agent, _NEXT).tolist() != ahead.tolist():
        raise Fail(f"{where}, your agent changed other numbers too. Only q[board_key(state), action] should "
                   "change.")


def _update_hint(got: float, old: float, best_ahead: float, lr: float, gamma: float) -> str:
    """What a wrong q[2] after the step that goes on tells of the mistake ("" when it tells nothing)."""

    def towards(target):  # the update with this target
        return old + lr * (target - old)

    own_row = [0.0] * 9
    own_row[2] = old  # the row of the board it moved on, as the check set it
    if close(got, old):
        return " It did not change: train should change self.q[board_key(state), action] in place."
    if close(got, gamma * best_ahead):
        return " It jumped all the way to the target: move only learning_rate of the way."
    if close(got, towards(best_ahead)):
        return (" It forgot the discount: the target is reward + discount * (the best value among the "
                "legal moves of the next board).")
    if any(close(got, towards(gamma * value)) for value in (max(own_row), 0.0)):
        return (" It looked ahead from the wrong board: the next board is next_state, the board when it is "
                "your agent's turn again (after the opponent's reply), so look ahead in "
                "self.q[board_key(next_state)].")
    return ""


def _check_last_step(agent: Agent, settings) -> None:
    """The last step of a game: nothing to look ahead to."""
    lr, gamma = settings["learning_rate"], settings["discount"]
    end = [1, 2, 1, 0, 1, 2, 2, 0, 0]
    after = [1, 2, 1, 0, 1, 2, 2, 0, 1]
    _set_row(agent, after, [30.0] * 9)
    agent.adapter("train", end, 8, after, 20.0, True)
    got = float(_row(agent, end)[8])
    if close(got, lr * (20.0 + gamma * 30.0)):
        raise Fail(f"After a winning last move (board {_picture(end)}, move 8, reward 20, terminated=True), q[8] "
                   f"became {got:.4g}: it looked ahead although the game is over. When terminated is True the "
                   "target is just the reward.")
    if not close(got, lr * 20.0):
        raise Fail(f"After a winning last move (reward 20, terminated=True) from a new row, q[8] should become "
                   f"{lr} × 20 = {lr * 20.0:g}, but it is {got:.4g}.")


def _check_greedy_choice(agent: Agent, rng) -> None:
    """Choosing with epsilon 0: the best move among the legal ones only."""
    agent.set("epsilon", 0.0)
    board = [2, 0, 1, 0, 1, 0, 2, 0, 0]
    legal = [1, 3, 5, 7, 8]
    values = np.round(rng.uniform(-2, 2, size=9), 2)
    best = legal[int(rng.integers(len(legal)))]
    values[best] = 5.0
    values[[0, 2, 4, 6]] = 9.0  # taken squares hold the largest numbers: they must be ignored
    _set_row(agent, board, values)
    chose = agent.act(board)
    if chose in (0, 2, 4, 6):
        raise Fail(f"With epsilon=0 on the board {_picture(board)}, your agent chose square {chose}, which is "
                   "taken. Choose only among legal_actions(state == 0): the empty squares.")
    if chose != best:
        swap_hint = ""
        if _row(agent, _swap(board)).any() or chose not in legal:
            swap_hint = " Does it look up the row of board_key(state)?"
        raise Fail(f"With epsilon=0 on the board {_picture(board)}, where the q-values of the empty squares "
                   f"{legal} are {values[legal].tolist()}, your agent chose {chose}, not the best legal square "
                   f"{best}.{swap_hint}")


def _check_new_agent_choices(fresh: Agent) -> None:
    """A new agent: ties at random among the legal moves, and random moves that are legal ones."""
    fresh.set("epsilon", 0.0)
    board = [1, 2, 0, 0, 1, 0, 2, 0, 0]
    picks = {fresh.act(board) for _ in range(150)}
    empty = {i for i, c in enumerate(board) if c == 0}
    if not picks <= empty:
        raise Fail(f"On the board {_picture(board)} a new agent chose the taken square(s) {sorted(picks - empty)}. "
                   "Choose only among the empty squares.")
    if picks != empty:
        raise Fail(f"A new agent (all q-values 0) with epsilon=0 on the board {_picture(board)} only ever chose "
                   f"{sorted(picks)}: break ties at random among the best legal moves, with self.rng.")
    fresh.set("epsilon", 1.0)
    picks = {fresh.act(board) for _ in range(150)}
    if not picks <= empty:
        raise Fail(f"With epsilon=1 on the board {_picture(board)} your agent chose the taken square(s) "
                   f"{sorted(picks - empty)}: a random move must be a random LEGAL move.")
    if picks != empty:
        raise Fail(f"With epsilon=1 your agent only ever chose {sorted(picks)} on the board {_picture(board)}: "
                   "a random move should be any empty square.")


def _check_reduce_greediness(low: Agent, settings) -> None:
    want = settings["epsilon"] * settings["epsilon_decay"]
    low.method("reduce_greediness")
    if not close(low.get("epsilon"), want):
        raise Fail(f"After one reduce_greediness(), epsilon should go from {settings['epsilon']} to {want:g}, "
                   f"but it is {shown(low.get('epsilon'))}.")
    low.set("epsilon", settings["epsilon_min"] * 1.001)
    low.method("reduce_greediness")
    if not close(low.get("epsilon"), settings["epsilon_min"]):
        raise Fail(f"Epsilon went below its floor epsilon_min={settings['epsilon_min']}: "
                   "self.epsilon = max(self.epsilon * self.epsilon_decay, self.epsilon_min).")


def _check_seed(new, seed: int) -> None:
    """The same seed makes the same moves, another seed other moves (``new(seed)`` makes an agent)."""

    def moves(agent_seed):
        twin = new(agent_seed)
        return [twin.act([0] * 9) for _ in range(40)]

    if moves(seed) != moves(seed):
        raise Fail("Two agents made with the same seed chose different moves: make self.rng = "
                   "np.random.default_rng(seed) in __init__ and take every random number from it.")
    if moves(seed) == moves(seed + 1):
        raise Fail("Agents made with different seeds chose exactly the same moves: make the random generator "
                   "from the seed it is given, self.rng = np.random.default_rng(seed).")


# --------------------------------------------------------------------------------------------
# Exercise 4: the trained agent against the random player
# --------------------------------------------------------------------------------------------

class TrainedAgent(Task):
    """Exercise 4: the trained agent, greedy and moving first, beats the random player. Params: seed, games."""

    name = "tictactoe_q.TrainedAgent"

    def run(self, student):
        games = int(self.params.get("games", 300))
        seeds = np.random.default_rng(int(self.params.get("seed", 0))).integers(10 ** 9, size=games)
        env = TicTacToeEnv(opponent="random", first_player="agent")
        outcomes = {"win": 0, "loss": 0, "draw": 0, "illegal": 0}
        for game_seed in seeds:
            state, info = env.reset(seed=int(game_seed))
            terminated = False
            while not terminated:
                move = student.call("move", [int(c) for c in state], label="Your agent's get_action")
                if type(move) is not int or not 0 <= move <= 8:
                    raise Fail(f"On the board {_picture(state)} your agent returned {shown(move)}, but a move is a "
                               "whole number from 0 to 8.")
                if info["action_mask"][move] == 0:
                    raise Fail(f"On the board {_picture(state)} your agent played square {move}, which is taken "
                               "(an illegal move loses the game). Choose only among the empty squares.")
                state, _, terminated, _, info = env.step(move)
            outcomes[info["outcome"]] += 1
        wins, losses = outcomes["win"] / games, outcomes["loss"] / games
        record = (f"In {games} games against the random player, moving first and playing its best moves, your agent "
                  f"won {wins:.1%}, lost {losses:.1%} and drew {outcomes['draw'] / games:.1%}.")
        if wins < MIN_WINS or losses > MAX_LOSSES:
            need = f"It needs at least {MIN_WINS:.0%} wins and at most {MAX_LOSSES:.0%} losses."
            raise Fail(f"{record} {need} Did the training cell run to the end with the lesson's settings? Check that "
                       "train uses the reward and looks ahead (Exercise 3), and that reduce_greediness lowers epsilon.")
        return record
