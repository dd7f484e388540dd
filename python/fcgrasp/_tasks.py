"""The Ray runner's task body, in a module of its own so that workers import it by name."""

from __future__ import annotations

from typing import Tuple


def plan_entry(line: int, text: str) -> Tuple[bool, str]:
    """Plans manifest line ``line`` as ``fcgrasp batch`` does: ``(planned, result_line)``."""
    from . import _fcgrasp

    return _fcgrasp.result_line(line, text)
