"""What grading prints: only what a teacher can act on."""

from __future__ import annotations

import warnings


def quiet_gradebook() -> None:
    """Hide the SQLAlchemy session warnings nbgrader's gradebook code trips on every student.

    They say nothing a teacher can act on and bury the lines that do.
    """
    warnings.filterwarnings("ignore", message=r".*not in session, add operation along", module=r"nbgrader\b")
