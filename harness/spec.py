"""Experiment specs (TOML): parsing, validation against the registry, and the plan of runs.

A spec looks like::

    name = "smoke"
    runs = 3
    master_seed = 1
    budget = 2000               # function evaluations; or iterations = 100 with population = 20
    dims = [10]                 # omit for problems with a default dimension
    target_stop = false         # the CEC rule: stop once the error is below 1e-8
    group = 16                  # runs of a cell computed together by lockstep optimizers (same results)
    restart = true              # start an optimizer again when it returns early (false: that fails the run)
    problems = ["classic-sphere", "classic-*", { name = "uav-1", dims = [120] }]   # names, patterns, tables

    [[optimizers]]
    name = "random-search"

    [[optimizers]]
    name = "de"
    label = "de-cr09"           # a labelled variant
    params = { CR = 0.9 }

``optimizers`` may also be a plain list of names.
"""

from __future__ import annotations

import fnmatch
import hashlib
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from harness import registry
from harness.errors import HarnessError
from harness.keys import RunKey

TOP_KEYS = {
    "name": "experiment name (string)",
    "description": "free text",
    "runs": "runs per (optimizer, problem, dimension)",
    "master_seed": "integer from which every run's seed derives",
    "budget": 'function evaluations per run, or "official" (each problem\'s own at each dimension)',
    "budget_per_dim": "function evaluations per run per dimension (the CEC protocol: 10000)",
    "control": "the label the report compares every other optimizer against",
    "iterations": "iterations per run (with population)",
    "population": "population size given to every optimizer's pop_size",
    "dims": "dimensions",
    "target_stop": "stop a run once its error is below 1e-8",
    "group": "runs of a cell computed together by a lockstep optimizer (1: each alone; results are the same)",
    "restart": "start an optimizer again when it returns before the budget is used (default true)",
    "problems": "problem names or patterns",
    "optimizers": "optimizer names or tables",
}
OPTIMIZER_KEYS = {"name", "label", "params"}


@dataclass(frozen=True)
class OptimizerSpec:
    label: str
    name: str
    params: dict[str, Any]


@dataclass(frozen=True)
class Experiment:
    name: str
    runs: int
    master_seed: int
    budget: int
    iterations: int | None
    dims: tuple[int | None, ...]
    target_stop: bool
    problems: tuple[str, ...]
    optimizers: tuple[OptimizerSpec, ...]
    text: str = ""
    budget_per_dim: int | None = None
    control: str | None = None
    problem_dims: dict[str, tuple[int | None, ...]] = field(default_factory=dict)  # per-problem overrides
    official_budget: bool = False  # each problem's protocol sets the budget at each dimension
    group: int = 16
    restart: bool = True  # harness.restarts; false keeps an early return a failure

    def overridden(self, runs: int | None = None, budget: int | None = None) -> Experiment:
        """The same experiment with fewer runs or another budget (for quick looks; keys change with them)."""
        changes: dict = {}
        if runs is not None:
            changes["runs"] = runs
        if budget is not None:
            changes.update(budget=budget, iterations=None, budget_per_dim=None, official_budget=False)
        return replace(self, **changes)

    @property
    def spec_hash(self) -> str:
        return hashlib.sha256(self.text.encode()).hexdigest()

    def plan(self) -> list[RunKey]:
        """Every run of the experiment, each with its parameters resolved against the registry."""
        keys = []
        for opt in self.optimizers:
            params = tuple(sorted(registry.get_optimizer(opt.name).resolve(opt.params).items()))
            for problem in self.problems:
                entry = registry.problem_entry(problem)
                for dim in self.problem_dims.get(problem, self.dims):
                    d = registry.check_dim(entry, dim)
                    if self.official_budget:
                        if entry.protocol is None:
                            raise HarnessError(
                                f'budget = "official": problem {problem!r} has no official protocol'
                            )
                        budget = entry.protocol.budget(d)
                    else:
                        budget = self.budget_per_dim * d if self.budget_per_dim else self.budget
                    for run in range(self.runs):
                        keys.append(
                            RunKey(
                                opt.label,
                                opt.name,
                                params,
                                problem,
                                d,
                                budget,
                                run,
                                self.master_seed,
                                self.target_stop,
                                self.iterations,
                                self.restart,
                            )
                        )
        return keys


def _fail(where: str, message: str) -> HarnessError:
    return HarnessError(f"{where}: {message}")


def _int(
    where: str, data: dict[str, Any], key: str, default: int | None = None, minimum: int = 1
) -> int | None:
    value = data.get(key, default)
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise _fail(where, f"{key!r} must be an integer >= {minimum}, got {value!r}")
    return value


def _optimizer(where: str, item: Any, population: int | None) -> OptimizerSpec:
    if isinstance(item, str):
        item = {"name": item}
    if not isinstance(item, dict) or not isinstance(item.get("name"), str):
        raise _fail(where, "each entry of 'optimizers' must be a name or a table with a 'name'")
    extra = set(item) - OPTIMIZER_KEYS
    if extra:
        raise _fail(where, f"optimizer key {sorted(extra)[0]!r} is not valid (valid: label, name, params)")
    params = item.get("params", {})
    if not isinstance(params, dict):
        raise _fail(where, f"'params' of optimizer {item['name']!r} must be a table")
    info = registry.get_optimizer(item["name"])
    if population is not None:
        if "pop_size" not in info.params:
            raise _fail(where, f"'population' is set but optimizer {info.name!r} has no pop_size parameter")
        params = {"pop_size": population, **params}
    info.resolve(params)  # fail now, naming the parameter, rather than in every run
    label = item.get("label", item["name"])
    if not isinstance(label, str) or not label:
        raise _fail(where, f"'label' of optimizer {item['name']!r} must be a non-empty string")
    return OptimizerSpec(label, info.name, params)


def _problems(where: str, items: Any) -> tuple[tuple[str, ...], dict[str, tuple[int, ...]]]:
    """Problem names (patterns expanded) and the dimensions of entries written as ``{name, dims}`` tables."""
    if not isinstance(items, list) or not items:
        raise _fail(where, "'problems' must be a non-empty list of problem names or patterns")
    chosen: list[str] = []
    own_dims: dict[str, tuple[int, ...]] = {}
    for item in items:
        dims = None
        if isinstance(item, dict):
            extra = set(item) - {"name", "dims"}
            if extra or not isinstance(item.get("name"), str):
                raise _fail(where, "a problem table needs 'name' and may have 'dims' (nothing else)")
            dims = item.get("dims")
            if (
                not isinstance(dims, list)
                or not dims
                or not all(isinstance(d, int) and not isinstance(d, bool) and d > 0 for d in dims)
            ):
                raise _fail(
                    where, f"'dims' of problem {item['name']!r} must be a non-empty list of positive integers"
                )
            item = item["name"]
        elif not isinstance(item, str):
            raise _fail(where, f"each problem must be a name or a {{name, dims}} table, got {item!r}")
        name = item
        if any(c in name for c in "*?["):
            # every family is loaded only for a pattern (opfunu's takes seconds to load)
            matched = fnmatch.filter(registry.available_problems(), name)
            if not matched:
                raise _fail(where, f"problem pattern {name!r} matches no registered problem")
        else:
            registry.problem_entry(name)
            matched = [name]
        chosen += [m for m in matched if m not in chosen]
        if dims is not None:
            own_dims.update({m: tuple(dims) for m in matched})
    return tuple(chosen), own_dims


def parse(text: str, where: str = "spec", default_name: str = "experiment") -> Experiment:
    """Parse and validate a spec; every mistake is a one-line error naming the key and what is wrong."""
    try:
        return _parse(text, where, default_name)
    except HarnessError as exc:
        message = str(exc)
        raise HarnessError(message if message.startswith(f"{where}: ") else f"{where}: {message}") from None


def _parse(text: str, where: str, default_name: str) -> Experiment:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise _fail(where, f"not valid TOML ({exc})") from None
    extra = set(data) - set(TOP_KEYS)
    if extra:
        raise _fail(where, f"key {sorted(extra)[0]!r} is not valid (valid: {', '.join(sorted(TOP_KEYS))})")
    for key in ("optimizers", "problems"):
        if key not in data:
            raise _fail(where, f"missing key {key!r} ({TOP_KEYS[key]})")
    name = data.get("name", default_name)
    if not isinstance(name, str) or not name:
        raise _fail(where, "'name' must be a non-empty string")
    runs = _int(where, data, "runs", 1)
    master_seed = _int(where, data, "master_seed", 0, minimum=0)
    population = _int(where, data, "population")
    iterations = _int(where, data, "iterations")
    budget = data.get("budget")
    official = budget == "official"
    if official:
        budget = 1  # a placeholder: plan() takes each problem's official budget
    per_dim = _int(where, data, "budget_per_dim")
    if sum(x is not None for x in (budget, iterations, per_dim)) > 1:
        raise _fail(where, "give one of 'budget', 'budget_per_dim' or 'iterations' (with 'population')")
    if per_dim is not None:
        budget = per_dim  # a placeholder: plan() multiplies by each dimension
    elif iterations is not None:
        if population is None:
            raise _fail(where, "'iterations' needs 'population' (evaluations = iterations x population)")
        budget = iterations * population
    elif budget is None:
        raise _fail(where, "missing key 'budget' (function evaluations per run) or 'iterations'")
    budget = _int(where, {"budget": budget}, "budget")
    dims = data.get("dims")
    if dims is None:
        dims = [None]
    elif (
        not isinstance(dims, list)
        or not dims
        or not all(isinstance(d, int) and not isinstance(d, bool) and d > 0 for d in dims)
    ):
        raise _fail(where, f"'dims' must be a non-empty list of positive integers, got {dims!r}")
    target_stop = data.get("target_stop", False)
    if not isinstance(target_stop, bool):
        raise _fail(where, f"'target_stop' must be true or false, got {target_stop!r}")
    restart = data.get("restart", True)
    if not isinstance(restart, bool):
        raise _fail(where, f"'restart' must be true or false, got {restart!r}")
    opts = data["optimizers"]
    if not isinstance(opts, list) or not opts:
        raise _fail(where, "'optimizers' must be a non-empty list")
    optimizers = tuple(_optimizer(where, item, population) for item in opts)
    labels = [o.label for o in optimizers]
    dupes = sorted({label for label in labels if labels.count(label) > 1})
    if dupes:
        raise _fail(where, f"optimizer label {dupes[0]!r} is used twice; give variants distinct 'label's")
    problems, problem_dims = _problems(where, data["problems"])
    control = data.get("control")
    if control is not None and control not in labels:
        raise _fail(where, f"control {control!r} is not one of the optimizer labels ({', '.join(labels)})")
    group = _int(where, data, "group", 16)
    experiment = Experiment(
        name,
        runs,
        master_seed,
        budget,
        iterations,
        tuple(dims),
        target_stop,
        problems,
        optimizers,
        text,
        per_dim,
        control,
        problem_dims,
        official,
        group,
        restart,
    )
    experiment.plan()  # dimensions are checked against each problem here, before anything runs
    return experiment


def load(path: str | Path) -> Experiment:
    """Read and validate the spec at ``path``."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise HarnessError(f"cannot read spec {str(path)!r}: {exc.strerror}") from None
    return parse(text, where=str(path), default_name=path.stem)
