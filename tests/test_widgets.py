"""The hyperparameter explorer trains the student's class with exactly the slider values, live."""

import numpy as np
import pytest

import helpers
from helpers.widgets import Explorer

PNG = b"\x89PNG\r\n\x1a\n"


def frozen_lake():
    return helpers.make("FrozenLake-v1", is_slippery=False)


class RecordingAgent:
    """Remembers how it was made and how it was used; always walks right."""

    made_with: list[dict] = []

    def __init__(self, **settings):
        RecordingAgent.made_with.append(settings)
        self.epsilon = settings["epsilon"]
        self.steps = self.games = 0

    def get_action(self, state):
        return 2

    def train(self, experience):
        assert isinstance(experience, helpers.Experience)
        self.steps += 1

    def reduce_greediness(self):
        self.games += 1


class QAgent:
    """A real Q-learning agent (the lesson's answer), to see the explorer train something that learns."""

    def __init__(self, learning_rate=0.5, discount=0.95, epsilon=1.0, epsilon_decay=0.99, epsilon_min=0.05, seed=0):
        self.learning_rate, self.discount = learning_rate, discount
        self.epsilon, self.epsilon_decay, self.epsilon_min = epsilon, epsilon_decay, epsilon_min
        self.q = np.zeros((16, 4))
        self.rng = np.random.default_rng(seed)

    def get_action(self, state):
        if self.rng.random() < self.epsilon:
            return int(self.rng.integers(4))
        return int(self.rng.choice(np.flatnonzero(self.q[state] == self.q[state].max())))

    def train(self, experience):
        s, a, s2, r, done = experience
        target = r if done else r + self.discount * self.q[s2].max()
        self.q[s, a] += self.learning_rate * (target - self.q[s, a])

    def reduce_greediness(self):
        self.epsilon = max(self.epsilon * self.epsilon_decay, self.epsilon_min)


class StubAgent:
    def __init__(self, learning_rate=0.5, discount=0.95, epsilon=1.0, epsilon_decay=0.99):
        raise NotImplementedError()


class StubMethodAgent(RecordingAgent):
    def get_action(self, state):
        raise NotImplementedError()


class BrokenAgent(RecordingAgent):
    def get_action(self, state):
        return "left"


@pytest.fixture(autouse=True)
def fresh_records():
    RecordingAgent.made_with.clear()


def test_button_trains_with_exactly_the_slider_values(capfd):
    explorer = Explorer(frozen_lake, RecordingAgent, agent_kwargs={"seed": 3})
    chosen = {"epsilon": 0.37, "epsilon_decay": 0.955, "learning_rate": 0.08, "discount": 0.61, "games": 40}
    for name, value in chosen.items():
        explorer.sliders[name].value = value
    pictures = []
    explorer.image.observe(lambda change: pictures.append(bytes(change["new"])), names="value")

    explorer.button.click()

    games = chosen.pop("games")
    assert RecordingAgent.made_with == [{**chosen, "seed": 3}]
    assert explorer.agent.games == games and explorer.agent.steps > 0
    assert len(explorer.scores) == games
    assert len(pictures) > 2, "the learning curve should be redrawn while training, not only at the end"
    assert all(p.startswith(PNG) for p in pictures)
    assert len(set(pictures)) == len(pictures), "each redraw shows more games"
    assert "Trained 40 games" in explorer.status.value
    assert explorer.error is None and not explorer.button.disabled
    out, err = capfd.readouterr()
    assert err == "" and out == ""


def test_redraw_interval_can_be_chosen():
    explorer = Explorer(frozen_lake, RecordingAgent, games=20, refresh_every=5)
    pictures = []
    explorer.image.observe(lambda change: pictures.append(change["new"]), names="value")
    explorer.train()
    assert len(pictures) == 4  # after games 5, 10, 15, and the final picture at 20


def test_real_agent_learns_and_status_reports_success(capfd):
    explorer = Explorer(frozen_lake, QAgent, games=600, goal=1)
    scores = explorer.train()
    assert len(scores) == 600 and np.mean(scores[-100:]) > 0.5
    assert "reached the goal" in explorer.status.value
    assert "it scores <b>1</b> in 6 steps" in explorer.status.value
    assert capfd.readouterr().err == ""


def test_sliders_start_at_the_agent_class_defaults():
    explorer = Explorer(frozen_lake, QAgent)
    assert explorer.values() == {"epsilon": 1.0, "epsilon_decay": 0.99, "learning_rate": 0.5, "discount": 0.95,
                                 "games": 500}
    chosen = Explorer(frozen_lake, QAgent, learning_rate=0.2, games=100).values()
    assert chosen["learning_rate"] == 0.2 and chosen["games"] == 100


def test_unfinished_agent_shows_a_friendly_message(capfd):
    for agent_class in (StubAgent, StubMethodAgent):
        explorer = Explorer(frozen_lake, agent_class, games=10, exercise="Exercise 4")
        assert explorer.train() == []
        assert "isn't finished yet" in explorer.status.value and "Exercise 4" in explorer.status.value
        assert isinstance(explorer.error, NotImplementedError)
        assert not explorer.button.disabled
    assert capfd.readouterr().err == ""


def test_other_errors_show_in_the_status_line(capfd):
    explorer = Explorer(frozen_lake, BrokenAgent, games=10)
    explorer.button.click()
    assert isinstance(explorer.error, helpers.InvalidActionError)
    assert "Training stopped with an error" in explorer.status.value
    assert "&#x27;left&#x27;" in explorer.status.value  # the agent's answer, safely escaped
    assert capfd.readouterr().err == ""


def test_bad_arguments_are_explained():
    with pytest.raises(TypeError, match="function that makes the game"):
        Explorer(frozen_lake(), RecordingAgent)
    with pytest.raises(TypeError, match="class itself"):
        Explorer(frozen_lake, QAgent())
    with pytest.raises(ValueError, match="from 0.0 to 1.0"):
        Explorer(frozen_lake, RecordingAgent, epsilon=1.5)


def test_it_displays_as_a_widget():
    bundle = Explorer(frozen_lake, RecordingAgent)._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" in bundle


def test_the_picture_is_an_empty_learning_curve_before_the_first_train():
    explorer = Explorer(frozen_lake, QAgent, games=100, goal=1)
    for picture in (explorer.image, explorer.table_image):
        assert bytes(picture.value).startswith(PNG), "an empty Image widget shows as a broken picture"
    assert explorer.scores == []
    before = bytes(explorer.image.value), bytes(explorer.table_image.value)
    explorer.train()
    assert bytes(explorer.image.value) != before[0] and bytes(explorer.table_image.value) != before[1]


def test_ten_games_speak_of_the_last_game_not_the_last_1_games():
    explorer = Explorer(frozen_lake, RecordingAgent, games=10)
    explorer.train()
    assert "last 1 games" not in explorer.status.value
    assert "Average score of the last game:" in explorer.status.value
    explorer.sliders["games"].value = 20
    explorer.train()
    assert "Average score of the last 2 games:" in explorer.status.value


def test_after_training_it_shows_the_q_table_and_counts_the_squares_learned():
    explorer = Explorer(frozen_lake, QAgent, games=500, goal=1, discount=0.0)
    empty = bytes(explorer.table_image.value)
    explorer.train()
    assert bytes(explorer.table_image.value).startswith(PNG) and bytes(explorer.table_image.value) != empty
    learned = int(np.sum([not np.all(row == row[0]) for i, row in enumerate(explorer.agent.q)
                          if i not in (5, 7, 11, 12, 15)]))
    assert learned == 1  # with discount 0 only square 14, next to the goal, learns (square 11 is a hole)
    assert f"on <b>{learned}</b> of the 11 squares" in explorer.status.value

    plain = Explorer(frozen_lake, RecordingAgent, games=10)  # no q-table: the empty one stays
    plain.train()
    assert "favourite move" not in plain.status.value
    cartpole = Explorer(lambda: helpers.make("CartPole-v1"), RecordingAgent, games=10)  # no map: no q-table picture
    assert cartpole.table_image not in cartpole.widget.children[-1].children


class BoxAgent(RecordingAgent):
    """An agent with one more setting, a whole number, that the explorer must pass on."""

    def __init__(self, boxes=6, **settings):
        super().__init__(boxes=boxes, **settings)
        self.q = np.zeros((boxes * boxes, 2))


def test_more_sliders_reach_the_agent_and_a_picture_is_drawn_after_training():
    from helpers.plots import plot_learning_curve

    drawn = []

    def picture(agent):
        drawn.append(agent)
        return plot_learning_curve([0, 1])

    explorer = Explorer(lambda: helpers.make("MountainCar-v0"), BoxAgent, games=10, picture=picture,
                        more_sliders={"boxes": ("boxes", 2, 30, 1, "boxes for each number")})
    boxes = explorer.sliders["boxes"]
    assert boxes.value == 6 and isinstance(boxes.value, int)  # starts at the class's default
    assert explorer.table_image.layout.display == "none"  # no picture before the first run
    boxes.value = 9
    explorer.button.click()
    assert RecordingAgent.made_with[-1]["boxes"] == 9
    assert drawn == [explorer.agent] and explorer.agent.q.shape == (81, 2)
    assert bytes(explorer.table_image.value[:8]) == PNG and explorer.table_image.layout.display is None


def test_games_slider_can_go_further_and_the_status_speaks_of_the_game():
    class Winner(RecordingAgent):
        def get_action(self, state):  # the first empty square: beats nobody, but follows the rules
            return int(np.flatnonzero(state == 0)[0])

    def tic_tac_toe():
        return helpers.make("TicTacToe-v0")

    explorer = Explorer(tic_tac_toe, Winner, games=8000, max_games=10000, goal=20, goal_words="were won",
                        report=lambda agent: f"tested <{type(agent).__name__}>")
    assert explorer.sliders["games"].max == 10000 and explorer.sliders["games"].value == 8000
    explorer.sliders["games"].value = 30
    explorer.train()
    status = explorer.status.value
    assert "Games that were won:" in status and "reached the goal" not in status
    assert "tested &lt;Winner&gt;" in status  # the report's line, escaped
    with pytest.raises(ValueError, match="max_games"):
        Explorer(tic_tac_toe, Winner, max_games=5)
    with pytest.raises(ValueError, match="games=8000 is outside"):
        Explorer(tic_tac_toe, Winner, games=8000)  # without max_games, 3000 is the most


def test_the_empty_plot_spans_the_games_scores(monkeypatch):
    import helpers.widgets as widgets

    drawn = []
    real_png = widgets._png
    monkeypatch.setattr(widgets, "_png", lambda fig: drawn.append(fig.axes[0].get_ylim()) or real_png(fig))
    Explorer(frozen_lake, QAgent, games=100, goal=200, score_range=(-300, 300))
    first = len(drawn)
    Explorer(frozen_lake, QAgent, games=100, goal=1)
    assert (-300, 300) in drawn[:first] and (-0.05, 1.05) in drawn[first:]
    with pytest.raises(ValueError, match="lowest below highest"):
        Explorer(frozen_lake, QAgent, score_range=(300, -300))
