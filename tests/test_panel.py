"""train_controls: the Train button and status line both training panels use."""

from helpers.panel import train_controls


def test_the_button_trains_and_the_pictures_have_their_widths():
    pressed = []
    button, status, pictures = train_controls(lambda: pressed.append(True), "Train a new one", ("520px", "380px"))
    button.click()
    assert pressed == [True]
    assert (button.description, button.tooltip, button.icon) == ("Train", "Train a new one", "play")
    assert status.value == "Choose settings, then press <b>Train</b>."
    assert [p.layout.width for p in pictures] == ["520px", "380px"] and all(p.format == "png" for p in pictures)
