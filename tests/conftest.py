"""Shared fixtures: the reference implementations and hypothesis profiles."""

from __future__ import annotations

import os
import signal
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

# Pictures render off-screen: the README's and the docstrings' examples draw with pyplot.
os.environ.setdefault("MPLBACKEND", "Agg")

# The reference implementations live beside the tests and are imported as `reference`.
sys.path.insert(0, str(Path(__file__).parent))

settings.register_profile(
    "ci",
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    derandomize=True,
)
settings.register_profile("dev", max_examples=200, deadline=None)
settings.register_profile("thorough", max_examples=2000, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture(autouse=True, scope="session")
def ctrl_c_reaches_the_children() -> Iterator[None]:
    """Children start with SIGINT's default disposition, whatever started pytest.

    A background job of a non-interactive shell (``cmd &``, ``nohup``) starts with SIGINT
    ignored and passes that on to every child, whose Python then installs no
    KeyboardInterrupt handler: the Ctrl-C tests' subprocesses could not be interrupted at all.
    A caught signal is reset to the default across exec, so catching it here is enough.
    """
    ignored = signal.getsignal(signal.SIGINT) == signal.SIG_IGN
    if ignored:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    if ignored:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
