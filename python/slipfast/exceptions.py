"""Exceptions raised by slipfast."""

from __future__ import annotations


class SlipError(Exception):
    """Base class of every slipfast error."""


class InvalidParameterError(SlipError, ValueError):
    """A model parameter or an argument is outside its valid range.

    The message names the parameter and its valid range. It is a ``ValueError``, so
    ``except ValueError`` catches it.
    """


class IntegrationError(SlipError, RuntimeError):
    """The stance integration hit its bounds (steps, step size or time) without a liftoff.

    Raised for a single point; inside a batch the point gets ``Status.NO_LIFTOFF`` instead.
    """
