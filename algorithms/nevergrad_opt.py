"""Nevergrad's optimizers (``nevergrad`` on PyPI, the ``external`` extra): NGOpt, TwoPointsDE, PSO, CMA."""

from __future__ import annotations

import builtins
import functools
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

from harness.adapters import Task, from_ask_tell, require

ng = require("nevergrad")


def _float(x: Any) -> float:
    return builtins.float(x.item() if isinstance(x, np.ndarray) else x)


@functools.cache
def _numpy_2_4() -> None:
    """nevergrad 1.0.12's MetaModel (NGOpt's choice at many budgets and dimensions) calls float() on the
    (1,)-array of a regression's prediction, which numpy >= 2.4 refuses (TypeError: only 0-dimensional
    arrays can be converted to Python scalars). That module alone gets a float() that takes a one-element
    array, as numpy before 2.4 did; nothing else changes, and nothing is patched where numpy still takes it.
    """
    try:
        float(np.zeros(1))
    except TypeError:
        import nevergrad.optimization.metamodel as metamodel

        metamodel.float = _float


@functools.cache
def _pycma_on_its_own_generator() -> None:
    """nevergrad 1.0.12's CmaFmin2 (NGOpt's choice, alone or inside a MetaModel, at most budgets) runs
    pycma's ``cma.fmin`` in a thread of its own and gives no ``seed``: pycma would reseed numpy's global
    generator from the clock and sample from it, while the MetaModel draws from the same generator in the
    main thread, so no run would repeat. A call without a seed or sampler gets a ``RandomState`` of its own,
    seeded from numpy's global generator at the call (which each run seeds from its own seed, and which the
    main thread does not touch while it waits for the thread's first point), and ``seed = nan`` (pycma's
    "leave numpy's generator alone"). Calls that bring their own seed or sampler are unchanged."""
    import cma

    given = cma.fmin

    @functools.wraps(given)
    def fmin(*args: Any, options: dict[str, Any] | None = None, **kwargs: Any) -> Any:
        own = np.random.RandomState(np.random.randint(2**31))
        return given(*args, options={"seed": np.nan, "randn": own.randn, **(options or {})}, **kwargs)

    cma.fmin = fmin


class _Nevergrad:
    """One nevergrad optimizer over an ``Array`` bounded by the box, asked ``num_workers`` candidates at a
    time (what nevergrad plans for: its optimizers choose and schedule by ``num_workers``)."""

    def __init__(self, name: str, task: Task, num_workers: int) -> None:
        _numpy_2_4()
        _pycma_on_its_own_generator()
        space = ng.p.Array(shape=(task.dim,), lower=task.lower, upper=task.upper)
        space.random_state = np.random.RandomState(task.seed)
        # Some of NGOpt's choices (scikit-learn's models in its MetaModel) draw from numpy's global state.
        np.random.seed(task.seed)
        chosen = ng.optimizers.registry[name]
        self.opt = chosen(parametrization=space, budget=task.budget, num_workers=num_workers)
        self.n = num_workers
        self.lower, self.upper = task.lower, task.upper

    def ask(self) -> np.ndarray:
        self.asked = [self.opt.ask() for _ in range(self.n)]
        # The box's edges are reached through a float transform: clip the last ulp, never more.
        return np.array([c.value for c in self.asked])

    def tell(self, X: np.ndarray, values: np.ndarray) -> None:
        with warnings.catch_warnings():  # nevergrad warns at every +inf (a NaN or inf of the problem),
            warnings.simplefilter("ignore")  # and its CMA, that it tells one point at a time
            for candidate, value in zip(self.asked, values.tolist(), strict=True):
                self.opt.tell(candidate, value)


def _variant(name: str) -> Callable[..., Any]:
    def factory(task: Task, *, num_workers: int = 1) -> _Nevergrad:
        if num_workers < 1:
            raise ValueError(f"num_workers must be >= 1, got {num_workers}")
        return _Nevergrad(name, task, num_workers)

    factory.__name__ = factory.__qualname__ = f"ng_{name.lower()}"
    factory.__doc__ = f"""Nevergrad's {name} (Rapin & Teytaud 2018, https://github.com/facebookresearch/nevergrad).

    Nevergrad's own defaults; its budget is the evaluations left, its random state seeded from the run.
    ``num_workers`` candidates are asked per batch and told together (nevergrad's setting for parallel
    evaluation; 1 is its sequential default).
    """
    return factory


ng_ngopt = from_ask_tell(_variant("NGOpt"))
ng_twopointsde = from_ask_tell(_variant("TwoPointsDE"))
ng_pso = from_ask_tell(_variant("PSO"))
ng_cma = from_ask_tell(_variant("CMA"))
