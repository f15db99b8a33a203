"""The scenarios shipped with the package, as TOML files inside it (``paper`` is Section V of
the paper, commented field by field).

``snakepath run circle`` runs the shipped ``circle.toml``; ``snakepath scenarios`` lists them
and ``snakepath scenarios circle`` prints one, to copy and edit. From Python::

    from snakepath import scenarios
    scenarios.names()            # ['circle', 'compare', 'paper', 'speed_step', 'waypoints']
    scenarios.load("circle")     # a validated Scenario
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path as FilePath
from typing import TYPE_CHECKING

from .. import scenario as _scenario

if TYPE_CHECKING:
    from ..scenario import Scenario

__all__ = ["load", "names", "resolve", "text"]


def _files():
    return resources.files(__name__)


def names() -> list[str]:
    """The names of the shipped scenarios, sorted.

    Returns
    -------
    list of str
        File names without ``.toml``.
    """
    return sorted(p.name[: -len(".toml")] for p in _files().iterdir() if p.name.endswith(".toml"))


def text(name: str) -> str:
    """The TOML text of a shipped scenario.

    Parameters
    ----------
    name : str
        One of :func:`names` (``.toml`` may be appended).

    Returns
    -------
    str
        The file's text, comments included.

    Raises
    ------
    ScenarioError
        No shipped scenario has that name.
    """
    stem = name[: -len(".toml")] if name.endswith(".toml") else name
    if stem not in names():
        raise _scenario.ScenarioError(f"no shipped scenario named {name!r} (shipped: {', '.join(names())})")
    return _files().joinpath(f"{stem}.toml").read_text(encoding="utf-8")


def load(name: str) -> Scenario:
    """A shipped scenario by name.

    Parameters
    ----------
    name : str
        One of :func:`names`.

    Returns
    -------
    Scenario
    """
    import tomllib

    return _scenario.Scenario.from_dict(tomllib.loads(text(name)), source=f"shipped scenario {name!r}")


def resolve(spec) -> Scenario:
    """A scenario from a file path or, when no such file exists, from a shipped name.

    Parameters
    ----------
    spec : str or pathlib.Path
        ``path/to/file.toml`` or a name from :func:`names` (``circle``).

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        A file name that cannot be read, or a bare name that is not shipped (the message
        lists the shipped names).
    """
    path = FilePath(spec)
    if path.is_file():
        return _scenario.Scenario.from_toml(path)
    stem = path.name[: -len(".toml")] if path.name.endswith(".toml") else path.name
    if str(spec) in (stem, f"{stem}.toml") and stem in names():
        return load(stem)
    if path.suffix or len(path.parts) > 1:  # meant as a file: say why it cannot be read
        return _scenario.Scenario.from_toml(path)
    raise _scenario.ScenarioError(
        f"{spec}: no such scenario file and no shipped scenario of that name "
        f"(shipped: {', '.join(names())}; `snakepath scenarios` lists them)"
    )
