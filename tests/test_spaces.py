"""action_problem and describe_discrete: what an action space accepts, said in words."""

import numpy as np
import pytest
from gymnasium import spaces

from helpers.spaces import action_names_for, action_problem, describe_discrete, plain_fit

CARTPOLE = action_names_for("CartPole-v1")


@pytest.mark.parametrize("good", [0, 1, np.int64(1), np.array(1)])
def test_valid_discrete_actions(good):
    assert action_problem(good, spaces.Discrete(2), CARTPOLE) is None


def test_discrete_with_a_start():
    space = spaces.Discrete(3, start=-1)
    assert action_problem(-1, space) is None
    assert "from -1 to 1" in action_problem(2, space)


def test_names_are_used_for_small_spaces_only():
    assert describe_discrete(spaces.Discrete(2), CARTPOLE) == "one whole number: 0 (push left) or 1 (push right)"
    assert describe_discrete(spaces.Discrete(9), {0: "corner"}) == "one whole number from 0 to 8"


def test_continuous_versions_have_no_names():
    assert action_names_for("MountainCarContinuous-v0") == {}
    assert action_names_for("MountainCar-v0")[2] == "accelerate right"
    assert action_names_for(None) == {}


@pytest.mark.parametrize(
    "bad, words",
    [
        (np.array([1]), "a numpy array of shape (1,)"),
        (1.0, "a decimal number"),
        (np.bool_(True), "True/False"),
        ((0,), "a tuple"),
    ],
)
def test_wrong_kinds_for_discrete(bad, words):
    assert words in action_problem(bad, spaces.Discrete(2), CARTPOLE)


def test_box_shapes_and_ranges():
    box = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
    assert action_problem([0.5, -0.5], box) is None
    assert "a list of 2 decimal number(s)" in action_problem([0.5], box)
    assert "out of range" in action_problem([0.5, 2.0], box)
    assert "nan" in action_problem([np.inf, 0.0], box)
    assert "a list of 2" in action_problem("fast", box)
    image = spaces.Box(0, 255, shape=(2, 2), dtype=np.uint8)
    assert "shape (2, 2)" in action_problem([1, 2], image)


def test_other_spaces_fall_back_to_contains():
    space = spaces.MultiBinary(3)
    assert action_problem(np.array([0, 1, 0], dtype=np.int8), space) is None
    assert "does not accept" in action_problem("x", space)


# ---- plain_fit: the quick test must accept exactly what action_problem accepts --------------

DISCRETE_CASES = [
    0, 1, 2, -1, 10**20, np.int64(1), np.int32(0), np.uint8(1), np.int8(-1), np.uint64(2), np.int16(5),
    True, False, np.bool_(True), 1.0, np.float32(1.0), float("nan"), np.array(1), np.array([1]),
    [1], (0,), None, "1",
]
BOX = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
BOX_CASES = [
    np.array([0.5, -0.5], dtype=np.float32), np.array([1.0, -1.0], dtype=np.float32),
    np.array([1.5, 0.0], dtype=np.float32), np.array([np.nan, 0.0], dtype=np.float32),
    np.array([np.inf, 0.0], dtype=np.float32), np.array([0.5], dtype=np.float32),
    np.array([[0.5, 0.5]], dtype=np.float32), np.array([0, 1], dtype=np.int64), [0.5, -0.5], 0.5, None,
    np.array([0.5, -0.5]), np.array([1.5, 0.0]), np.array([np.nan, 0.0]), np.array([0.0, -np.inf]),
    np.array([1.00000001, 0.0]), np.array([0.5, 0.25], dtype=np.float16),
]
BIG_BOX = spaces.Box(-1.0, 1.0, shape=(10,), dtype=np.float32)  # more numbers than a game's push: numpy checks it
BIG_BOX_CASES = [np.zeros(10, dtype=np.float32), np.full(10, 2.0, dtype=np.float32),
                 np.full(10, np.nan, dtype=np.float32), np.zeros(10), np.zeros(9, dtype=np.float32)]
UNBOUNDED = spaces.Box(-np.inf, np.inf, shape=(1,), dtype=np.float32)
UNBOUNDED_CASES = [np.array([3.0], dtype=np.float32), np.array([np.inf], dtype=np.float32),
                   np.array([-np.inf], dtype=np.float32), np.array([np.nan], dtype=np.float32),
                   np.array([3.0]), np.array([3.5e38]), np.array([-1e300])]  # float64: too big for a float32
INT_BOX = spaces.Box(0, 10, shape=(2,), dtype=np.int64)
INT_BOX_CASES = [np.array([1, 2]), np.array([1.0, 2.0]), np.array([11, 0]), np.array([0.5, 2.0])]
# Valid actions the quick test leaves to action_problem (a 0-d array, a list, another dtype).
SLOW_BUT_VALID = {repr(np.array(1)), repr([0.5, -0.5]), repr(np.array([0, 1], dtype=np.int64)),
                  repr(np.array([1.00000001, 0.0])),  # above 1, but 1 once it is a float32
                  repr(np.zeros(10)),  # a big box's numpy check wants the space's own dtype
                  repr(np.array([1.0, 2.0])), repr(np.array([0.5, 2.0]))}  # floats for a box of whole numbers


@pytest.mark.parametrize(
    "space, action",
    [(spaces.Discrete(2), a) for a in DISCRETE_CASES]
    + [(spaces.Discrete(3, start=-1), a) for a in DISCRETE_CASES]
    + [(BOX, a) for a in BOX_CASES]
    + [(BIG_BOX, a) for a in BIG_BOX_CASES]
    + [(INT_BOX, a) for a in INT_BOX_CASES]
    + [(UNBOUNDED, a) for a in UNBOUNDED_CASES],
    ids=repr,
)
def test_plain_fit_accepts_exactly_the_valid_actions(space, action):
    valid = action_problem(action, space) is None
    if repr(action) in SLOW_BUT_VALID:
        assert valid and not plain_fit(space)(action)
    else:
        assert bool(plain_fit(space)(action)) is valid


def test_plain_fit_knows_the_usual_actions():
    assert plain_fit(spaces.Discrete(4))(3) and plain_fit(spaces.Discrete(4))(np.int64(3))
    assert plain_fit(BOX)(BOX.sample())
    assert not plain_fit(spaces.Discrete(4))(4)


def test_other_spaces_always_ask_action_problem():
    assert not plain_fit(spaces.MultiBinary(3))(np.array([0, 1, 0], dtype=np.int8))


def test_a_box_of_one_number_says_so_plainly():
    box = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)  # MountainCarContinuous-v0's actions
    assert action_problem([0.5], box) is None
    bare = action_problem(0.5, box)
    assert "a list of 1 decimal number between -1.0 and 1.0" in bare and "like [0.5]" in bare
    assert "out of range" in action_problem([1.5], box)
    assert "like" not in action_problem(None, box) and "like" not in action_problem([0.1, 0.2], box)
