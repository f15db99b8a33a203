"""Hints for the messages of a rejected input: the field a misspelt name probably meant, and the
unit a value far outside its range was probably typed in."""

from __future__ import annotations

import difflib
import math
import types
import typing

from pydantic import BaseModel

#: above this the gait frequency (rad/s) is more likely a value in degrees per second: the
#: paper's omega is 80 deg/s = 1.40 rad/s (Section V), and no snake robot undulates at 10 rad/s
FREQUENCY_HINT_RAD_S = 10.0


def did_you_mean(word: str, choices) -> str:
    """`` (did you mean `CHOICE`?)`` for the choice closest to ``word``, or ``""``.

    Parameters
    ----------
    word : str
        What was typed.
    choices : iterable of str
        What it could have been.

    Returns
    -------
    str
        The hint with a leading space, empty when nothing is close (``difflib``'s ratio
        below 0.75).
    """
    close = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1, cutoff=0.75)
    return f" (did you mean `{close[0]}`?)" if close else ""


def _models(annotation) -> list[type[BaseModel]]:
    """The pydantic models an annotation can hold (through Optional, unions, Annotated, lists)."""
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _models(typing.get_args(annotation)[0])
    if origin in (typing.Union, types.UnionType, list, tuple, dict):
        return [m for arg in typing.get_args(annotation) for m in _models(arg)]
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return []


def fields_at(model: type[BaseModel], loc) -> list[str]:
    """The field names of the section that ``loc`` (a pydantic error location) ends in.

    Parameters
    ----------
    model : type
        The top pydantic model (``Scenario``).
    loc : sequence
        The error's location, e.g. ``("controller", "look_ahed")``; a discriminated union's
        tag (``("controller", "vhc", "look_ahed")``) is followed to its member.

    Returns
    -------
    list of str
        The fields of the section holding the last element of ``loc`` (empty when the path
        leads to no model).
    """
    current = [model]
    for part in list(loc)[:-1]:
        following = []
        for m in current:
            field = m.model_fields.get(str(part))
            if field is not None:
                following += _models(field.annotation)
            else:  # a tag of a discriminated union, or a list index: keep the members it names
                tagged = [m for m in current if str(part) in _tags(m)]
                following += tagged or ([m] if isinstance(part, int) else [])
        current = list(dict.fromkeys(following)) or current
    names = [name for m in current for name in m.model_fields]
    return list(dict.fromkeys(names))


def _tags(model: type[BaseModel]) -> set[str]:
    """The literal values of ``model``'s ``type`` field (its tag in a discriminated union)."""
    field = model.model_fields.get("type")
    if field is None:
        return set()
    return (
        {str(a) for a in typing.get_args(field.annotation)} if typing.get_origin(field.annotation) else set()
    )


def unit_hint(where: str, value) -> str:
    """A hint that a value was typed in another unit than the one the field uses, or ``""``.

    Parameters
    ----------
    where : str
        The field, e.g. ``"gait.frequency"``.
    value : object
        Its value.

    Returns
    -------
    str
        The hint with a leading space (``" (did you type degrees per second? 80 deg/s = 1.396
        rad/s)"``), empty when the value is plausible.
    """
    if not isinstance(value, int | float) or isinstance(value, bool) or not math.isfinite(value):
        return ""
    name = where.rsplit(".", 1)[-1]
    if name in ("frequency", "omega_min", "omega_max") and abs(value) > FREQUENCY_HINT_RAD_S:
        return (
            f" (in rad/s; did you type degrees per second? {value:g} deg/s = {math.radians(value):.4g} rad/s)"
        )
    return ""


def unit_warnings(scenario) -> list[str]:
    """Fields of a scenario whose values look typed in another unit (:func:`unit_hint`).

    Parameters
    ----------
    scenario : Scenario
        A validated scenario.

    Returns
    -------
    list of str
        ``"gait.frequency = 80 rad/s (...did you type degrees per second?...)"`` per field.
    """
    out = []
    checks = [("gait.frequency", scenario.gait.frequency)]
    speed = getattr(scenario, "speed", None)
    if speed is not None:
        checks += [("speed.omega_min", speed.omega_min), ("speed.omega_max", speed.omega_max)]
    for where, value in checks:
        hint = unit_hint(where, value)
        if hint:
            out.append(f"{where} = {value:g}{hint}")
    return out
