"""What the course's training panels share: a Train button, a status line and pictures.

:class:`helpers.widgets.Explorer` and :class:`helpers.network.Trainer` are both built from it.
"""

from __future__ import annotations

from typing import Callable

import ipywidgets as widgets


def train_controls(on_train: Callable[[], None], tooltip: str, widths: tuple[str, ...]):
    """The Train button (a click calls ``on_train()``), the status line under it, and one empty
    picture per width.

    >>> button, status, pictures = train_controls(lambda: None, "Train it", ("500px", "300px"))
    >>> button.description, len(pictures), pictures[1].layout.width
    ('Train', 2, '300px')
    """
    button = widgets.Button(description="Train", button_style="success", icon="play", tooltip=tooltip)
    button.on_click(lambda _button: on_train())
    pictures = [widgets.Image(format="png", layout=widgets.Layout(width=width)) for width in widths]
    status = widgets.HTML("Choose settings, then press <b>Train</b>.")
    return button, status, pictures
