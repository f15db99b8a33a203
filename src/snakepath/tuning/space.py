"""Search spaces: bounds over dotted scenario fields, read from TOML.

A space file has one table, ``[params]``, whose keys are dotted scenario fields (quoted, as
``snakepath sweep --set`` names them) and whose values give the range::

    [params]
    "gait.amplitude" = { low = 0.25, high = 0.8 }               # a float range
    "controller.look_ahead" = { low = 0.5, high = 5.0, log = true }   # sampled in log space
    "controller.swing_harmonics" = { low = 1, high = 3 }         # an int field: integers
    "guidance.type" = { choices = ["los", "integral_los"] }      # one of the values
    "gait.frequency" = [0.6, 2.5]                                # short for { low, high }

A range is of integers when the field holds an integer in the base scenario
(``controller.swing_harmonics``), else of floats; ``step`` quantises it. Each controller has a
default space (``snakepath tune --controller NAME --print-space`` prints it), shipped as
``snakepath/tuning/spaces/NAME.toml``.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from importlib import resources

from ..scenario import CONTROLLER_TYPES, Scenario, ScenarioError, read_scenario_file
from ..sweep import assign_field

__all__ = ["Param", "SearchSpace", "default_space", "default_space_text"]

_KEYS = {"low", "high", "log", "step", "choices"}


@dataclass(frozen=True)
class Param:
    """One searched scenario field.

    Parameters
    ----------
    field : str
        Dotted scenario field, e.g. ``"gait.amplitude"``.
    kind : str
        ``"float"``, ``"int"`` or ``"categorical"``.
    low, high : float or int, optional
        Bounds of a range (inclusive).
    log : bool
        Sample the logarithm (bounds > 0).
    step : float or int, optional
        Quantisation of a range.
    choices : tuple, optional
        The values of a categorical parameter.
    """

    field: str
    kind: str
    low: float | int | None = None
    high: float | int | None = None
    log: bool = False
    step: float | int | None = None
    choices: tuple | None = None

    def distribution(self):
        """The Optuna distribution of this parameter.

        Returns
        -------
        optuna.distributions.BaseDistribution
        """
        from optuna.distributions import CategoricalDistribution, FloatDistribution, IntDistribution

        if self.kind == "categorical":
            return CategoricalDistribution(list(self.choices))
        if self.kind == "int":
            return IntDistribution(int(self.low), int(self.high), log=self.log, step=int(self.step or 1))
        return FloatDistribution(float(self.low), float(self.high), log=self.log, step=self.step)

    def contains(self, value) -> bool:
        """Whether ``value`` is a value this parameter can take.

        Parameters
        ----------
        value : object

        Returns
        -------
        bool
        """
        if self.kind == "categorical":
            return value in self.choices
        if isinstance(value, bool) or not isinstance(value, int | float):
            return False
        if self.kind == "int" and (not isinstance(value, int) or (value - self.low) % (self.step or 1)):
            return False
        if self.kind == "float" and self.step is not None:
            k = (value - self.low) / self.step
            if abs(k - round(k)) > 1e-9:
                return False
        return self.low <= value <= self.high


@dataclass(frozen=True)
class SearchSpace:
    """The searched fields of a study, in file order.

    Parameters
    ----------
    params : tuple of Param
    source : str
        Where it was read from (named in error messages).
    """

    params: tuple[Param, ...]
    source: str = "space"

    @property
    def fields(self) -> tuple[str, ...]:
        """The dotted field names."""
        return tuple(p.field for p in self.params)

    def distributions(self) -> dict:
        """``{field: optuna distribution}``.

        Returns
        -------
        dict
        """
        return {p.field: p.distribution() for p in self.params}

    def apply(self, base: Scenario, values: dict, *, name: str | None = None) -> Scenario:
        """``base`` with each field set to its value in ``values`` (validated).

        Parameters
        ----------
        base : Scenario
        values : dict
            ``{field: value}``.
        name : str, optional
            The new scenario's name.

        Returns
        -------
        Scenario

        Raises
        ------
        ScenarioError
            The combination is not a valid scenario (the message names the field).
        """
        data = base.to_dict()
        for field, value in values.items():
            assign_field(data, field, value, option=self.source)
        if name is not None:
            data["name"] = name
        return Scenario.from_dict(data, source=f"{self.source} {values}")

    def values_of(self, scenario: Scenario) -> dict | None:
        """The scenario's own values of the searched fields, or None when one of them lies
        outside its range (or is unset).

        Parameters
        ----------
        scenario : Scenario

        Returns
        -------
        dict or None
        """
        data = scenario.to_dict()
        out = {}
        for p in self.params:
            value = _lookup(data, p.field)
            if p.kind == "float" and isinstance(value, int) and not isinstance(value, bool):
                value = float(value)
            if value is None or not p.contains(value):
                return None
            out[p.field] = value
        return out

    def to_dict(self) -> dict:
        """The space as the ``[params]`` table of a space file.

        Returns
        -------
        dict
        """
        table = {}
        for p in self.params:
            if p.kind == "categorical":
                table[p.field] = {"choices": list(p.choices)}
                continue
            entry = {"low": p.low, "high": p.high}
            if p.log:
                entry["log"] = True
            if p.step is not None:
                entry["step"] = p.step
            table[p.field] = entry
        return {"params": table}

    @classmethod
    def from_dict(cls, data: dict, base: Scenario, source: str = "space") -> SearchSpace:
        """Read and check a space table against the scenario it varies.

        Parameters
        ----------
        data : dict
            ``{"params": {field: range}}``.
        base : Scenario
            Decides int versus float ranges and checks that every field exists.
        source : str
            Named in error messages.

        Returns
        -------
        SearchSpace

        Raises
        ------
        ScenarioError
            One line naming the entry and what to do.
        """
        if not isinstance(data, dict) or set(data) - {"params"}:
            extra = sorted(set(data) - {"params"}) if isinstance(data, dict) else []
            raise ScenarioError(f"{source}: a space file has one table, [params] (found {extra})")
        table = data.get("params")
        if not isinstance(table, dict) or not table:
            raise ScenarioError(
                f'{source}: [params] is empty; add e.g. "gait.amplitude" = {{ low = 0.3, high = 0.8 }}'
            )
        base_data = base.to_dict()
        params = []
        for field, spec in table.items():
            params.append(_param(field, spec, base_data, source))
            probe = {field: params[-1].choices[0] if params[-1].kind == "categorical" else params[-1].low}
            _check_field(base, field, probe[field], source)
        return cls(tuple(params), source)

    @classmethod
    def from_toml(cls, path, base: Scenario) -> SearchSpace:
        """Read a space file (format: module docstring).

        Parameters
        ----------
        path : str or os.PathLike
        base : Scenario

        Returns
        -------
        SearchSpace
        """
        return cls.from_dict(read_scenario_file(path), base, source=str(path))


def _lookup(data: dict, field: str):
    node = data
    for key in field.split("."):
        if not isinstance(node, dict) or key not in node:
            return None
        node = node[key]
    return node


def _check_field(base: Scenario, field: str, value, source: str) -> None:
    """The field exists in the scenario schema (a typo is an error before any run)."""
    data = base.to_dict()
    try:
        assign_field(data, field, value, option=source)
        Scenario.from_dict(data, source=source)
    except ScenarioError as exc:
        text = str(exc)
        foreign = (
            "Extra inputs are not permitted",
            "not a field of [",
            "not a section of a scenario",
            "not a field of controller type",
            "is a value, not a section",
        )
        if any(reason in text for reason in foreign):
            raise ScenarioError(f"{source}: [params] {field!r} is not a scenario field ({text})") from None
        # other problems (a value the scenario rejects) are the range's to show per trial


def _param(field: str, spec, base_data: dict, source: str) -> Param:
    where = f"{source}: [params] {field!r}"
    if not isinstance(field, str) or not field or any(not k for k in field.split(".")):
        raise ScenarioError(f'{where}: name a dotted scenario field such as "gait.amplitude"')
    if isinstance(spec, list):
        if len(spec) != 2:
            raise ScenarioError(f"{where}: a range is [low, high] (got {spec!r})")
        spec = {"low": spec[0], "high": spec[1]}
    if not isinstance(spec, dict):
        raise ScenarioError(
            f"{where}: give {{ low = ..., high = ... }} or {{ choices = [...] }} (got {spec!r})"
        )
    unknown = sorted(set(spec) - _KEYS)
    if unknown:
        raise ScenarioError(
            f"{where}: unknown key(s) {', '.join(unknown)} (use low, high, log, step or choices)"
        )
    if "choices" in spec:
        choices = spec["choices"]
        if set(spec) != {"choices"}:
            raise ScenarioError(f"{where}: choices cannot be combined with low/high/log/step")
        if not isinstance(choices, list) or not choices:
            raise ScenarioError(f"{where}: choices must be a non-empty list")
        if any(isinstance(c, dict | list) for c in choices):
            raise ScenarioError(f"{where}: choices must be numbers, booleans or strings")
        return Param(field, "categorical", choices=tuple(choices))
    if "low" not in spec or "high" not in spec:
        raise ScenarioError(f"{where}: a range needs both low and high")
    low, high, log, step = spec["low"], spec["high"], spec.get("log", False), spec.get("step")
    for name, v in (("low", low), ("high", high), ("step", step)):
        if v is None and name == "step":
            continue
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise ScenarioError(f"{where}: {name} must be a finite number (got {v!r})")
    if not isinstance(log, bool):
        raise ScenarioError(f"{where}: log must be true or false (got {log!r})")
    if not low < high:
        raise ScenarioError(f"{where}: low must be < high (got {low} and {high})")
    if log and low <= 0:
        raise ScenarioError(f"{where}: log = true needs low > 0 (got {low})")
    if step is not None and (step <= 0 or log):
        raise ScenarioError(f"{where}: step must be > 0 and cannot be combined with log")
    current = _lookup(base_data, field)
    integer = isinstance(current, int) and not isinstance(current, bool)
    if integer:
        if not all(isinstance(v, int) for v in (low, high)) or (
            step is not None and not isinstance(step, int)
        ):
            raise ScenarioError(f"{where}: the field holds an integer; give integer low, high and step")
        if step is not None and (high - low) % step:
            raise ScenarioError(f"{where}: high - low must be a multiple of step")
        return Param(field, "int", low, high, log, step)
    if isinstance(current, bool | str):
        raise ScenarioError(f"{where}: the field holds a {type(current).__name__}; give choices = [...]")
    if step is not None:
        k = (high - low) / step
        if abs(k - round(k)) > 1e-9:
            raise ScenarioError(f"{where}: high - low must be a multiple of step")
    return Param(field, "float", float(low), float(high), log, None if step is None else float(step))


def default_space_text(controller: str) -> str:
    """The TOML text of a controller's default space (comments included).

    Parameters
    ----------
    controller : str
        One of the scenario's controller types.

    Returns
    -------
    str
    """
    if controller not in CONTROLLER_TYPES:
        raise ScenarioError(f"controller must be one of {', '.join(CONTROLLER_TYPES)} (got {controller!r})")
    return resources.files(__package__).joinpath("spaces", f"{controller}.toml").read_text(encoding="utf-8")


def default_space(controller: str, base: Scenario) -> SearchSpace:
    """A controller's default space, checked against ``base``.

    Parameters
    ----------
    controller : str
    base : Scenario
        The base scenario (its controller switched to ``controller`` for the check).

    Returns
    -------
    SearchSpace
    """
    data = tomllib.loads(default_space_text(controller))
    return SearchSpace.from_dict(
        data, base.with_controller(controller), source=f"default space of {controller}"
    )
