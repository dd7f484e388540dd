"""Ctrl-C during a long plan raises KeyboardInterrupt, and the object plans again after."""

import os
import signal
import threading

import pytest

import fcgrasp


@pytest.mark.skipif(os.name != "posix", reason="sends SIGINT")
def test_sigint_stops_a_long_plan_with_keyboard_interrupt():
    obj = fcgrasp.builtin("airfoil")
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            # A million restarts of the epsilon search: hours, unless it is interrupted
            # (the time limit only keeps a broken interrupt from hanging the suite).
            obj.plan(friction=0.5, improve_restarts=1_000_000, time_limit=300)
    finally:
        timer.cancel()
    plan = obj.plan(friction=0.5, objective="first")
    assert plan["status"] == "form_closure"
