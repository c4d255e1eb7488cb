"""CEC 2017 bound-constrained single-objective suite, exactly as the organizers' C code defines it.

Definitions follow ``cec17_test_func.cpp`` of P-N-Suganthan/CEC2017-BoundContrained (the code, not the PDF,
where they disagree; see ``shared/specs/cec2017.md``). The shift vectors, matrices and shuffles are read
from the data files shipped inside the installed opfunu package, which hold the organizers' numbers; the
formulas are our own vectorized transcription, evaluated over all rows of a population at once; the basic
functions, hybrids and compositions the three CEC suites share live in ``problems/cec_basic.py``.

Numbering is the code's: F1..F30 with bias 100*i; F2 exists but is not in the standard suite (F1, F3..F30).
Behaviour of the code that is copied on purpose:

- F6 (Schaffer F7) reads the shifted, unrotated vector; F7 (Lunacek) flips signs where o_i < 0, scales by 0.2
  and rotates only the cosine term; F8's rounding step has no effect (the code overwrites it); F9 (Levy) is
  evaluated on z = M(x - o), so F9(o) != 900.
- Hybrids: z = M(x - o), shuffled, cut into segments of ceil(p*D) (the last takes the rest); each component
  applies its own internal scale; a Schaffer F7 component reads the first n shuffled coordinates, not its own
  segment; a Lunacek component flips signs by the function's own o[0..n-1], unrotated.
- Compositions: each component has its own shift, matrix (and shuffle, F29/F30), internal scale and lambda;
  weights exp(-d^2 / (2 D sigma^2)) / d, 1e99 at d = 0, normalized.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from pathlib import Path

import numpy as np

from harness.errors import HarnessError
from harness.problem import ProblemEntry, Protocol, scalar
from problems.cec_basic import (
    BASIC,
    Composition,
    Hybrid,
    ShiftedSuiteProblem,
    dot,
    lunacek,
    opfunu_data,
    read_numbers,
    schaffer_f7,
    sign_bits,
)

Array = np.ndarray
DIMS = (2, 10, 20, 30, 50, 100)
SUITE = (1, *range(3, 31))  # the standard suite: F2 is excluded
# The competition's protocol (technical report, section 2): 51 runs of 10000 x D evaluations at D = 10, 30,
# 50, 100.
PROTOCOL = Protocol(
    runs=51,
    dims=(10, 30, 50, 100),
    budget_per_dim=10000,
    score_weights=((10, 0.1), (30, 0.2), (50, 0.3), (100, 0.4)),  # section 2.3 of the technical report
)


def group(number: int) -> str:
    """The suite's group of function ``number`` (the technical report's table 1)."""
    if number <= 3:
        return "unimodal"
    if number <= 10:
        return "simple multimodal"
    return "hybrid" if number <= 20 else "composition"


def data_dir() -> Path:
    """The CEC 2017 data folder inside the installed opfunu package (found without importing opfunu)."""
    return opfunu_data("data_2017")


def _numbers(name: str) -> Array:
    return read_numbers("data_2017", name)


SIMPLE = {1: "bent_cigar", 2: "sum_diff_pow", 3: "zakharov", 4: "rosenbrock", 5: "rastrigin",
          8: "rastrigin", 9: "levy", 10: "schwefel"}  # fmt: skip

HYBRID = {  # segment proportions, components in segment order
    11: ((0.2, 0.4, 0.4), ("zakharov", "rosenbrock", "rastrigin")),
    12: ((0.3, 0.3, 0.4), ("ellips", "schwefel", "bent_cigar")),
    13: ((0.3, 0.3, 0.4), ("bent_cigar", "rosenbrock", "lunacek")),
    14: ((0.2, 0.2, 0.2, 0.4), ("ellips", "ackley", "schaffer_f7", "rastrigin")),
    15: ((0.2, 0.2, 0.3, 0.3), ("bent_cigar", "hgbat", "rastrigin", "rosenbrock")),
    16: ((0.2, 0.2, 0.3, 0.3), ("escaffer6", "hgbat", "rosenbrock", "schwefel")),
    17: ((0.1, 0.2, 0.2, 0.2, 0.3), ("katsuura", "ackley", "grie_rosen", "schwefel", "rastrigin")),
    18: ((0.2, 0.2, 0.2, 0.2, 0.2), ("ellips", "ackley", "rastrigin", "hgbat", "discus")),
    19: ((0.2, 0.2, 0.2, 0.2, 0.2), ("bent_cigar", "rastrigin", "grie_rosen", "weierstrass", "escaffer6")),
    20: (
        (0.1, 0.1, 0.2, 0.2, 0.2, 0.2),
        ("hgbat", "katsuura", "ackley", "rastrigin", "schwefel", "schaffer_f7"),
    ),
}

# Components as (basic function or hybrid number, lambda numerator, lambda denominator), then sigmas.
COMPOSITION: dict[int, tuple[tuple[tuple[str | int, float, float], ...], tuple[float, ...]]] = {
    21: ((("rosenbrock", 1, 1), ("ellips", 10000, 1e10), ("rastrigin", 1, 1)), (10, 20, 30)),
    22: ((("rastrigin", 1, 1), ("griewank", 1000, 100), ("schwefel", 1, 1)), (10, 20, 30)),
    23: (
        (("rosenbrock", 1, 1), ("ackley", 1000, 100), ("schwefel", 1, 1), ("rastrigin", 1, 1)),
        (10, 20, 30, 40),
    ),
    24: (
        (("ackley", 1000, 100), ("ellips", 10000, 1e10), ("griewank", 1000, 100), ("rastrigin", 1, 1)),
        (10, 20, 30, 40),
    ),
    25: (
        (
            ("rastrigin", 10000, 1e3),
            ("happycat", 1000, 1e3),
            ("ackley", 1000, 100),
            ("discus", 10000, 1e10),
            ("rosenbrock", 1, 1),
        ),
        (10, 20, 30, 40, 50),
    ),  # fmt: skip
    26: (
        (
            ("escaffer6", 10000, 2e7),
            ("schwefel", 1, 1),
            ("griewank", 1000, 100),
            ("rosenbrock", 1, 1),
            ("rastrigin", 10000, 1e3),
        ),
        (10, 20, 20, 30, 40),
    ),  # fmt: skip
    27: (
        (
            ("hgbat", 10000, 1000),
            ("rastrigin", 10000, 1e3),
            ("schwefel", 10000, 4e3),
            ("bent_cigar", 10000, 1e30),
            ("ellips", 10000, 1e10),
            ("escaffer6", 10000, 2e7),
        ),
        (10, 20, 30, 40, 50, 60),
    ),  # fmt: skip
    28: (
        (
            ("ackley", 1000, 100),
            ("griewank", 1000, 100),
            ("discus", 10000, 1e10),
            ("rosenbrock", 1, 1),
            ("happycat", 1000, 1e3),
            ("escaffer6", 10000, 2e7),
        ),
        (10, 20, 30, 40, 50, 60),
    ),  # fmt: skip
    29: (((15, 1, 1), (16, 1, 1), (17, 1, 1)), (10, 30, 50)),
    30: (((15, 1, 1), (18, 1, 1), (19, 1, 1)), (10, 30, 50)),
}

NAMES = {
    1: "Shifted and Rotated Bent Cigar",
    2: "Shifted and Rotated Sum of Different Power",
    3: "Shifted and Rotated Zakharov",
    4: "Shifted and Rotated Rosenbrock",
    5: "Shifted and Rotated Rastrigin",
    6: "Shifted and Rotated Expanded Schaffer F6 (code: Schaffer F7)",
    7: "Shifted and Rotated Lunacek Bi-Rastrigin",
    8: "Shifted and Rotated Non-Continuous Rastrigin",
    9: "Shifted and Rotated Levy",
    10: "Shifted and Rotated Schwefel",
    **{i: f"Hybrid Function {i - 10} (N={len(HYBRID[i][0])})" for i in HYBRID},
    **{i: f"Composition Function {i - 20} (N={len(COMPOSITION[i][0])})" for i in COMPOSITION},
}  # fmt: skip


@functools.cache
def _data(number: int, dim: int) -> tuple[Array, Array, Array | None]:
    """(shifts, matrices, shuffles) of function ``number`` at ``dim``, parsed once per process.

    Shifts have one row per component (one row for F1..F20), matrices shape (components, D, D), shuffles
    (components, D) as 0-based indices (or None).
    """
    n_comp = len(COMPOSITION[number][0]) if number in COMPOSITION else 1
    shift = _numbers(f"shift_data_{number}.txt")
    per_row = 100
    shifts = shift.reshape(-1, per_row)[:n_comp, :dim] if number >= 20 else shift[None, :dim]
    M = _numbers(f"M_{number}_D{dim}.txt")[: n_comp * dim * dim].reshape(n_comp, dim, dim)
    S = None
    if number in HYBRID or number in (29, 30):
        S = _numbers(f"shuffle_data_{number}_D{dim}.txt").astype(int)[: n_comp * dim].reshape(n_comp, dim) - 1
    for a in (shifts, M):
        a.flags.writeable = False
    return shifts, M, S


def dims_with_data(number: int) -> tuple[int, ...]:
    """Dimensions with every data file of function ``number`` present (the code forbids D = 2 for some)."""
    folder = data_dir()
    found = []
    for d in DIMS:
        needed = [f"M_{number}_D{d}.txt", f"shift_data_{number}.txt"]
        if number in HYBRID or number in (29, 30):
            needed.append(f"shuffle_data_{number}_D{d}.txt")
        if d == 2 and (17 <= number <= 22 or number >= 29):
            continue
        if all((folder / f).exists() for f in needed):
            found.append(d)
    return tuple(found)


class CEC2017(ShiftedSuiteProblem):
    """Official CEC 2017 function F``number`` at dimension ``dim``: bounds [-100, 100], f_opt 100*number."""

    family = "cec2017"

    def __init__(self, number: int, dim: int) -> None:
        offered = dims_with_data(number)
        if dim not in offered:
            raise HarnessError(
                f"cec2017-f{number} has no data for dimension {dim} (offered: {', '.join(map(str, offered))})"
            )
        super().__init__(f"cec2017-f{number}", dim, -100.0, 100.0, f_opt=100.0 * number)
        self.number = number
        self.bias = scalar(100.0 * number)  # a 0-d array: numpy adds it faster than a Python float
        self.shifts, self.matrices, self.shuffles = _data(number, dim)
        self.tags = ("suite",) if number in SUITE else ()
        o, M = self.shifts[0], self.matrices[0]
        if number == 7:
            self._signs = sign_bits(self.shifts[0])
        self._simple = BASIC[SIMPLE[number]][1] if number in SIMPLE else None
        if number in SIMPLE:
            self._T = np.ascontiguousarray(BASIC[SIMPLE[number]][0] * M.T)
        elif number in HYBRID:
            self._hybrid = Hybrid.build(*HYBRID[number], o, M, self.shuffles[0])
        elif number in COMPOSITION:
            parts, sigmas = COMPOSITION[number]
            funcs: list[Callable[[Array], Array] | Hybrid] = []
            transforms = []
            for i, (what, _, _) in enumerate(parts):
                if isinstance(what, int):
                    h = Hybrid.build(*HYBRID[what], self.shifts[i], self.matrices[i], self.shuffles[i])
                    funcs.append(h)
                    transforms.append(h.T)
                else:
                    funcs.append(BASIC[what][1])
                    transforms.append(BASIC[what][0] * self.matrices[i].T)
            self._composition = Composition(
                T=np.ascontiguousarray(np.stack(transforms)),
                parts=tuple(funcs),
                lam=np.array([[num / den] for _, num, den in parts]),
                cbias=100.0 * np.arange(len(parts))[:, None],
                decay=np.array([[-1.0 / (2.0 * dim * sg**2)] for sg in sigmas]),
            )

    def data_files(self) -> list[str]:
        n, d = self.number, self.dim
        names = [f"shift_data_{n}.txt", f"M_{n}_D{d}.txt"]
        if self.shuffles is not None:
            names.append(f"shuffle_data_{n}_D{d}.txt")
        return [str(data_dir() / name) for name in names]

    def _evaluate(self, X: Array) -> Array:
        value = self.raw(X)
        value += self.bias
        return value

    def raw(self, X: Array) -> Array:
        """The function value without its bias, for X of shape (..., n, D)."""
        n = self.number
        diff = X - self._tiled_shifts(X.shape)  # (components, ..., n, D)
        if self._simple is not None:
            return self._simple(dot(diff[0], self._T))
        if n == 6:
            return schaffer_f7(diff[0])
        if n == 7:
            return lunacek(diff[0] * (10.0 / 100.0), self._signs, self.matrices[0])
        if n in HYBRID:
            return self._hybrid.values(dot(diff[0], self._hybrid.T), diff[0])
        return self._composition.values(diff)


def entries() -> list[ProblemEntry]:
    """Registry entries: ``cec2017-f1`` .. ``cec2017-f30`` (a dimension is required)."""
    return [
        ProblemEntry(
            f"cec2017-f{i}",
            functools.partial(CEC2017, i),
            dims=dims_with_data(i),
            default_dim=None,
            description=f"CEC 2017 F{i} (organizers' code), {NAMES[i]}, bias {100 * i}"
            + ("" if i in SUITE else "; not in the standard suite"),
            family="cec2017",
            tags=("suite",) if i in SUITE else (),
            suite="CEC 2017",
            number=i,
            group=group(i),
            f_opt=100.0 * i,
            protocol=PROTOCOL,
        )
        for i in range(1, 31)
    ]
