"""One wording for every message that asks for an optional extra (``[project.optional-dependencies]``
in ``pyproject.toml``): ``WHAT needs the EXTRA extra (PACKAGE): pip install -e '.[EXTRA]'``."""

from __future__ import annotations


def install_command(extra: str) -> str:
    """The command that installs an extra into a source checkout (the README's install).

    Parameters
    ----------
    extra : str
        The extra's name, e.g. ``"mujoco"``.

    Returns
    -------
    str
        ``pip install -e '.[EXTRA]'``.
    """
    return f"pip install -e '.[{extra}]'"


def needs_extra(what: str, extra: str, package: str) -> str:
    """The message for something that needs an optional extra not installed.

    Parameters
    ----------
    what : str
        What needs it (``"snakepath tune"``, ``"Result.to_pandas"``).
    extra : str
        The extra's name.
    package : str
        The package the extra brings (``"Optuna"``).

    Returns
    -------
    str
        ``WHAT needs the EXTRA extra (PACKAGE): pip install -e '.[EXTRA]'``.
    """
    return f"{what} needs the {extra} extra ({package}): {install_command(extra)}"
