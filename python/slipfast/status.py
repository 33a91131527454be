"""Outcomes of one step of a map."""

from __future__ import annotations

import ast
import inspect
import itertools
import textwrap
from enum import IntEnum


class Status(IntEnum):
    """Why a step of a map is defined or not.

    Batch results carry an ``int8`` array of these codes (and a ``status_names`` view of them
    by name); wherever the status is not ``OK`` the state is NaN. The codes are stable.
    """

    OK = 0
    """The step is defined: the stance ended in a forward liftoff and, for the return map, the
    flight came back down to the touchdown height."""
    TOUCHDOWN_OUT_OF_RANGE = 1
    """No stance begins: the touchdown velocity does not compress the leg while swinging the
    body forward over the foot, which for d = 0 means δ outside the open range (β − π/2, β)
    (for a pitching body the range also depends on v, θ and θ̇)."""
    NO_LIFTOFF_ENERGY = 2
    """The liftoff point is out of the energy's reach: the gravity-free sweep, which ignores
    gravity, ends higher above the touchdown point than the touchdown energy can lift the body,
    so v_LO² < 0 in (2.14); these are the paper's "gaps" below v̄_SN at δ < 0 (sections 2.1.5,
    3.1; see docs/paper-notes.md)."""
    REVERSAL = 3
    """The body lifts off moving backwards (horizontal velocity ≤ 0, δ_LO ≥ π/2): the direction
    of locomotion reverses (section 2.1.5)."""
    STUMBLE = 4
    """The foot would have to pass below the ground: the flight never comes back down through
    the touchdown height, where the leg held at its touchdown angle just reaches the ground (the
    apex is below that height, or the hip reaches the ground first); (2.26) fails (section
    2.1.4)."""
    NAN_INPUT = 5
    """Nothing was computed: an input state was NaN, for instance fed back from an undefined
    step."""
    NUMERICAL_FAILURE = 6
    """No outcome could be decided: the parameters or the state are so extreme that the
    computation left floating-point range."""
    FALL = 7
    """The body hits the ground in stance: the centre of mass (for d > 0, the centre of mass or
    the hip) comes down to the ground before the leg is back at its rest length, or a pitching
    body is placed with its centre of mass already on the ground."""
    NO_LIFTOFF = 8
    """The leg had not extended back to its rest length when the integrator's bounds (the
    stance's time bound, ``max_steps``, the smallest step) ended the stance; a single point
    raises ``IntegrationError`` instead."""


def _attribute_docstrings(cls: type) -> dict[str, str]:
    """The docstrings written after the assignments of ``cls``'s body, by name, unwrapped.

    They are what Sphinx's autodoc shows for each member, but Python drops them when it
    compiles the class; they are read back from the source (none where it is not installed).
    """
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    except (OSError, TypeError, SyntaxError):
        return {}
    body = tree.body[0].body if tree.body and isinstance(tree.body[0], ast.ClassDef) else []
    docs = {}
    for statement, after in itertools.pairwise(body):
        if (
            isinstance(statement, ast.Assign)
            and isinstance(statement.targets[0], ast.Name)
            and isinstance(after, ast.Expr)
            and isinstance(after.value, ast.Constant)
            and isinstance(after.value.value, str)
        ):
            docs[statement.targets[0].id] = " ".join(after.value.value.split())
    return docs


def _document_members() -> None:
    """Give every member its description as ``__doc__``, and list them in the class docstring.

    ``help`` shows the class docstring but no member's own.
    """
    docs = _attribute_docstrings(Status)
    entries = []
    for member in Status:
        if member.name in docs:
            member.__doc__ = docs[member.name]
            indent = " " * 8
            text = textwrap.fill(
                docs[member.name], 96, initial_indent=indent, subsequent_indent=indent
            )
            entries.append(f"    {member.name} = {member.value}\n{text}")
    if entries:
        # The docstring's lines are indented by four spaces, its last one too.
        head = (Status.__doc__ or "").rstrip(" ")
        Status.__doc__ = f"{head}\n    Attributes\n    ----------\n" + "\n".join(entries) + "\n"


_document_members()
