"""Uniform random search: the sanity baseline every optimizer must beat by a wide margin."""

from __future__ import annotations

from collections.abc import Generator

import numpy as np

from algorithms._common import uniform
from harness.evaluator import ProblemView
from harness.streams import Streams, lockstep

DRAW = 4096  # about as many uniforms per draw, in whole batches


@lockstep
def random_search(
    problem: ProblemView, rng: Streams, *, pop_size: int = 30
) -> Generator[np.ndarray, np.ndarray, None]:
    """Uniform random search: batches of ``pop_size`` points drawn uniformly in the box, independently
    (lockstep: each run's batch from its own stream).

    The batches are drawn several at a time: a run's uniforms are one sequence, so they are the same
    numbers in the same order as one draw per batch, and a run of one point a batch does not pay a draw
    per point."""
    batches = max(1, DRAW // (pop_size * problem.dim))
    while True:
        # Not ``yield from``: the values sent back would go to the array's iterator, which takes none.
        for X in uniform(problem, rng, (batches, pop_size, problem.dim)).swapaxes(0, 1):  # noqa: UP028
            yield X
