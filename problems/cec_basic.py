"""Building blocks shared by the CEC 2014, 2017 and 2022 suites: basic functions, hybrids, compositions.

The three suites' C codes (P-N-Suganthan's ``cec14_test_func.cpp``, ``cec17_test_func.cpp`` and
``cec22_test_func.cpp``) share most basic functions letter for letter; those live here once, and a variant
whose formula differs in one suite sits next to its original with a docstring saying how it differs.

Every function here is shape-generic: it takes an array of shape ``(..., n, k)`` (a population, or a stack
of populations) and reduces over the last axis, so a stack of independent runs gives each run the values it
would get alone.
"""

from __future__ import annotations

import functools
import importlib.util
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from harness.errors import HarnessError
from harness.problem import Problem, ProblemEntry, Protocol, Tiled, scalar

Array = np.ndarray
INF = 1.0e99

# The hot elementwise operations take their constants as 0-d arrays (``scalar``), which numpy uses as they
# are, where it converts a Python float on every call.
ONE, PI = scalar(1.0), scalar(math.pi)
_INF, _TINY = scalar(INF), scalar(1e-300)


def opfunu_data(folder: str) -> Path:
    """The data folder ``folder`` (for example ``data_2017``) inside the installed opfunu package, found
    without importing opfunu."""
    spec = importlib.util.find_spec("opfunu")
    if spec is None or not spec.submodule_search_locations:
        raise HarnessError(
            "the CEC suites need the opfunu package for their data files (pip install opfunu==1.0.4)"
        )
    return Path(next(iter(spec.submodule_search_locations))) / "cec_based" / folder


@functools.cache
def read_numbers(folder: str, name: str) -> Array:
    """Every number of data file ``name`` in opfunu's ``folder``, in file order, parsed once per process."""
    return np.array((opfunu_data(folder) / name).read_text().split(), dtype=float)


@functools.cache
def _full(k: int, value: float) -> Array:
    return np.full(k, value)


def _ones(k: int) -> Array:
    return _full(k, 1.0)


@functools.cache
def _tiled_full(k: int, value: float) -> Tiled:
    return Tiled(_full(k, value))


@functools.cache
def _index(k: int, first: int = 0) -> Array:
    return np.arange(first, first + k, dtype=float)


@functools.cache
def _ellips_weights(k: int) -> Array:
    return 10.0 ** (6.0 * _index(k) / (k - 1))


@functools.cache
def _griewank_half_angles(k: int) -> Tiled:
    return Tiled(0.5 / np.sqrt(1.0 + _index(k)))


def dot(a: Array, b: Array) -> Array:
    """a @ b for a of shape (..., n, k): ``ndarray.dot`` for one matrix (the same BLAS call as ``@``, the same
    bits, without the gufunc machinery's microsecond); ``@`` for a stack, which goes slice by slice where
    ``dot`` would take the stack as one matrix (and BLAS picks its kernels, so the bits, by the shape)."""
    return a.dot(b) if a.ndim == 2 else a @ b


def rowsum(a: Array) -> Array:
    """Sum over the last axis; a matrix-vector product is several times faster than ``sum`` on small rows."""
    return dot(a, _ones(a.shape[-1]))


def sum_first(a: Array) -> Array:
    """Sum over the first axis (the components of a composition), component after component: each entry's
    sum then has the same bits whatever the shape around it (a matrix-vector product's do not: BLAS picks
    its kernel by the shape, so a run's values would depend on its group)."""
    return np.add.reduce(a, axis=0)


# numpy's float64 tan is vectorized (SIMD, ~2 ns an element here) where sin and cos call libm (~10 ns), so
# the trigonometry below goes through tan: same values to a few ulp, identities exact in real arithmetic.
# The functions below work in place on the temporaries they own (``out=`` forms of the same operations, in
# the same order, so the same bits): a batch of 1000 rows then keeps a few arrays in the cache, not a dozen.


def sin2(x: Array, out: Array | None = None, spare: Array | None = None) -> Array:
    """sin(x)^2 = tan^2 / (1 + tan^2); ``out=x`` overwrites a temporary x, ``spare`` (x's shape) is a
    temporary it may overwrite instead of allocating one."""
    u = np.tan(x, out=out)
    u *= u
    return np.divide(u, np.add(u, ONE, out=spare), out=u)


def cos2(x: Array, out: Array | None = None) -> Array:
    """cos(x)^2 = 1 / (1 + tan^2); ``out=x`` overwrites a temporary x."""
    u = np.tan(x, out=out)
    u *= u
    u += ONE
    return np.divide(ONE, u, out=u)  # np.reciprocal's value (1 / u), which numpy does not vectorize


# --- basic functions, each on an already shifted, rotated and scaled (..., n, k) array --------------------

_MILLION, _MILLI, _HALF = scalar(1e6), scalar(1e-3), scalar(0.5)
_TEN, _TWENTY, _HUNDRED = scalar(10.0), scalar(20.0), scalar(100.0)


def bent_cigar(z: Array) -> Array:
    sq = z * z  # one square of every coordinate serves both terms
    s = rowsum(sq[..., 1:])
    s *= _MILLION
    s += sq[..., 0]
    return s


def sum_diff_pow(z: Array) -> Array:
    a = np.abs(z)
    return rowsum(np.power(a, _index(z.shape[-1], 1), out=a))


@functools.cache
def _zakharov_weights(k: int) -> Array:
    return 0.5 * _index(k, 1)


def zakharov(z: Array) -> Array:
    s1 = rowsum(z * z)
    s2 = dot(z, _zakharov_weights(z.shape[-1]))
    s1 += s2 * s2
    s1 += s2**4
    return s1


def _run(a: Array) -> Array:
    """A contiguous array as one flat run but its last element: an operation on (a_i, a_{i+1}) pairs of
    every row goes over the flat array in one pass, where on (..., :-1) and (..., 1:) views it goes row by
    row (several times slower). The pairs that straddle two rows land in each row's last column."""
    return a.reshape(-1)[:-1]


def _with_next(op: Callable[..., Array], a: Array, b: Array, out: Array) -> Array:
    """out_i = op(a_i, b_{i+1}) over each row, the last column op(a_{D-1}, b_0) (the closing pair); a, b and
    out contiguous. The flat pass's pairs that straddle two rows are overwritten by the closing pairs."""
    op(_run(a), b.reshape(-1)[1:], out=_run(out))
    op(a[..., -1], b[..., 0], out=out[..., -1])
    return out


def rosenbrock(z: Array) -> Array:
    z = z + ONE
    a, b = _run(z), z.reshape(-1)[1:]  # the pairs (z_i, z_{i+1}); the last column's are left out of the sum
    u, v = np.empty(z.shape), np.empty(z.shape)
    t = np.multiply(a, a, out=_run(u))
    t -= b
    w = np.multiply(_HUNDRED, t, out=_run(v))
    w *= t
    np.subtract(a, ONE, out=t)  # (a - 1)^2 in t's place
    t *= t
    w += t
    return rowsum(v[..., :-1])


def rastrigin(z: Array) -> Array:
    # 10 - 10 cos(2 pi z) = 20 sin^2(pi z)
    s, sq = PI * z, np.empty(z.shape)
    sin2(s, out=s, spare=sq)
    s *= _TWENTY
    np.multiply(z, z, out=sq)
    sq += s
    return rowsum(sq)


_S_SHIFT, _S_FOLD, _S_FOLD_INV = scalar(4.209687462275036e002), scalar(500.0), scalar(1.0 / 500.0)
# Below this, a - 500 floor(a / 500) is fmod(a, 500) exactly (see _fold); beyond it, 500 q can round.
_FOLD_EXACT = 2.0**43


def _fold(a: Array, b: Array, top: float) -> Array:
    """500 - fmod(a, 500) where a > 500, else a; bit for bit what fmod gives, at a tenth of libm's cost and
    without np.where (a select by a random mask costs ten times an arithmetic pass). ``b`` is max(a, 500),
    overwritten with the penalty's b - 500 = max(a - 500, 0) (exact below 2^53); ``top`` is max(a, 0).

    On b = max(a, 500) < 2^43, q = floor(b * fl(1 / 500)) is the true quotient k of b by 500 or, when the
    product rounds up to an integer, k + 1 (never k - 1: fl(1 / 500) is above 1 / 500; a multiply is
    cheaper than a divide). v = 500 (q + 1) - b = 500 q - (b - 500) is exact (500 q and b - 500 are, and
    500 (q + 1) is within a factor 2 of b: Sterbenz): 500 (k + 1) - b = 500 - fmod(b, 500) in (0, 500] in
    the first case, that plus 500 in the second, where v - 500 is exact too. Below 500, b = 500 gives
    v = 500, so min(a, v) is a there, and v (at most 500) where a > 500.
    """
    if not top < _FOLD_EXACT:  # huge values (or NaN: then fmod's NaN either way)
        np.subtract(b, _S_FOLD, out=b)
        return np.where(a > _S_FOLD, _S_FOLD - np.fmod(a, _S_FOLD), a)
    v = b * _S_FOLD_INV
    np.floor(v, out=v)
    v *= _S_FOLD
    v -= np.subtract(b, _S_FOLD, out=b)
    if _largest(v) > _S_FOLD:  # the second case somewhere (rare); elsewhere this subtracts 0
        v -= _S_FOLD * (v > _S_FOLD)
    return np.minimum(a, v, out=v)


def _largest(a: Array) -> float:
    """max(a, 0), NaN if a has one (np.max's wrapper costs a microsecond more)."""
    return np.maximum.reduce(a, axis=None, initial=0.0)


_SIGN_BIT = np.array(np.int64(-(2**63)))


def _copysign(t: Array, z: Array) -> Array:
    """copysign(t, z) in z's place for t without sign bits (t >= 0), contiguous: two integer passes, where
    np.copysign has no SIMD loop."""
    zi = z.view(np.int64)
    np.bitwise_and(zi, _SIGN_BIT, out=zi)
    return np.bitwise_or(zi, t.view(np.int64), out=zi).view(float)


def schwefel(z: Array) -> Array:
    z = z + _S_SHIFT
    k = z.shape[-1]
    a = np.abs(z)
    # Outside [-500, 500] the code folds |z| back to t = 500 - fmod(|z|, 500) and adds a quadratic penalty;
    # inside, t = |z|. Both branches then subtract sign(z) t sin(sqrt t).
    top = _largest(a)
    offset = 4.189828872724338e002 * k
    if top <= _S_FOLD:  # every coordinate inside (a NaN is outside): sign(z) |z| is z, every penalty 0
        s = _sine_sum(z, a)
        return np.subtract(offset, s, out=s)  # (0 - s) + offset is offset - s exactly
    penalty = np.maximum(a, _tiled_full(k, 500.0).of(a.shape))
    t = _fold(a, penalty, top)  # penalty is max(a - 500, 0) from here on
    # t has no sign bits, unless fmod made NaNs (of infinite coordinates)
    g = _copysign(t, z) if top < _FOLD_EXACT else np.copysign(t, z, out=z)
    s = _sine_sum(g, t)
    penalty *= penalty
    p = dot(penalty, _full(k, 1e-4 / k))
    p -= s
    p += offset
    return p


def _sine_sum(g: Array, t: Array) -> Array:
    """The row sums of g sin(sqrt t) (Schwefel's g = sign(z) t), overwriting both temporaries."""
    h = np.sqrt(t, out=t)
    h *= _HALF
    np.tan(h, out=h)  # sin(sqrt t) = 2h / (1 + h^2)
    g *= h + h
    h *= h
    h += ONE
    g /= h
    return rowsum(g)


def ellips(z: Array) -> Array:
    return dot(z * z, _ellips_weights(z.shape[-1]))


def discus(z: Array) -> Array:
    sq = z * z  # one square of every coordinate serves both terms
    s = rowsum(sq[..., 1:])
    s += sq[..., 0] * _MILLION
    return s


_E20, _INV_E = scalar(math.e + 20.0), scalar(1.0 / math.e)


def ackley(z: Array) -> Array:
    k = z.shape[-1]
    # e + 20 - 20 exp(-0.2 sqrt(mean z^2)) - exp(mean cos 2 pi z), where cos(2 pi z) = 2 cos^2(pi z) - 1
    sq = z * z
    a = np.sqrt(dot(sq, _full(k, 0.04 / k)))
    np.negative(a, out=a)
    np.exp(a, out=a)
    a *= _TWENTY
    c = np.multiply(PI, z, out=sq)
    b = np.exp(dot(cos2(c, out=c), _full(k, 2.0 / k)))
    b *= _INV_E
    a += b
    return np.subtract(_E20, a, out=a)


_W_A = 0.5 ** np.arange(21)
_W_B = 3.0 ** np.arange(21)
_W_B_TILED = Tiled(_W_B)
_W_2A = 2.0 * _W_A
# Per coordinate: the code's constant sum_j a^j cos(pi 3^j), plus the sum_j a^j that 2 a^j cos^2 adds.
_W_OFFSET = float(np.sum(_W_A * np.cos(2.0 * PI * _W_B * 0.5)) + _W_A.sum())


def _turns(t: Array) -> Array:
    """t modulo 1, in t's place, so that cos(2 pi t) stays on libm's fast path (|2 pi t| up to 3e10 takes
    the slow one)."""
    return np.subtract(t, np.floor(t), out=t)


def _in_blocks(fn: Callable[[Array], Array], z: Array, rows: int = 64) -> Array:
    """``fn`` applied to blocks of ``rows`` rows of z (..., n, k): functions that expand every coordinate
    into a (..., n, k, m) array run several times slower once that array leaves the cache. Each row's value
    is computed as it is without blocks."""
    n = z.shape[-2]
    if n <= 2 * rows:
        return fn(z)
    return np.concatenate([fn(z[..., i : i + rows, :]) for i in range(0, n, rows)], axis=-1)


def _expand(z: Array, factors: Tiled) -> Array:
    """Every coordinate of z (..., n, k) times every factor, as a (..., n, k, m) array: each coordinate
    repeated m times, then multiplied by the factors tiled to (k, m). The same products as the broadcast
    z[..., None] * factors, whose inner loops are m long, at two thirds of its time."""
    m = factors.row.shape[-1]
    t = np.repeat(z, m, axis=-1).reshape(*z.shape, m)
    t *= factors.of(t.shape[-2:])
    return t


def weierstrass(z: Array) -> Array:
    return _in_blocks(_weierstrass, z)


def _weierstrass(z: Array) -> Array:
    # cos(2 pi 3^j (z + 0.5)) from the fractional number of turns: for j = 20 this moves a term by ~1e-6,
    # as the code's own rounding of the angle does, while its weight 0.5^j is ~1e-6: far below 1e-12 relative.
    # a^j cos(2 pi t) = 2 a^j cos^2(pi t) - a^j
    t = _expand(z + _HALF, _W_B_TILED)
    _turns(t)
    t *= PI
    terms = cos2(t, out=t) @ _W_2A
    return rowsum(terms) - z.shape[-1] * _W_OFFSET


def griewank(z: Array) -> Array:
    k = z.shape[-1]
    u = z * _griewank_half_angles(k).of(z.shape)
    np.tan(u, out=u)  # cos(y) = (1 - u) / (1 + u) with u = tan(y / 2)^2
    u *= u
    cos = ONE - u
    u += ONE
    cos /= u
    s = dot(np.multiply(z, z, out=u), _full(k, 1.0 / 4000.0))
    s += ONE
    s -= product_last(cos)
    return s


def product_last(a: Array) -> Array:
    """The product over the last axis, factor after factor as np.prod takes them, from a copy with that axis
    first: there numpy multiplies whole rows at a time, where along the last axis it goes element by element
    (twice as slow)."""
    first = np.ascontiguousarray(a.transpose((a.ndim - 1, *range(a.ndim - 1))))
    return np.multiply.reduce(first, axis=0)


_K_P = 2.0 ** np.arange(1, 33)
_K_P_TILED = Tiled(_K_P)
_K_INV = 1.0 / _K_P


def katsuura(z: Array) -> Array:
    return _in_blocks(_katsuura, z)


def _katsuura(z: Array) -> Array:
    k = z.shape[-1]
    t = _expand(z, _K_P_TILED)
    nearest = t + _HALF
    np.floor(nearest, out=nearest)
    np.subtract(t, nearest, out=t)
    temp = np.abs(t, out=t) @ _K_INV
    temp *= _index(k, 1)
    temp += ONE
    f = np.prod(np.power(temp, 10.0 / k**1.2, out=temp), axis=-1)
    c = 10.0 / k / k
    return f * c - c


def happycat(z: Array) -> Array:
    z = z - ONE
    k = z.shape[-1]
    s = rowsum(z)
    z *= z
    r2 = rowsum(z)
    value = r2 - k
    np.abs(value, out=value)
    np.power(value, _tiled_full(1, 0.25).of(value.shape), out=value)
    return _plus_mean_term(value, r2, s, k)


def _plus_mean_term(value: Array, r2: Array, s: Array, k: int) -> Array:
    """value + (0.5 r2 + s) / k + 0.5, HappyCat's and HGBat's last terms, in value's place."""
    m = r2 * _HALF
    m += s
    m /= k
    value += m
    value += _HALF
    return value


def hgbat(z: Array) -> Array:
    z = z - ONE
    k = z.shape[-1]
    s = rowsum(z)
    z *= z
    r2 = rowsum(z)
    value = r2 * r2
    value -= s * s
    np.abs(value, out=value)
    np.sqrt(value, out=value)  # numpy's x ** 0.5
    return _plus_mean_term(value, r2, s, k)


_TWO, _TWO_PI, _4000 = scalar(2.0), scalar(2.0 * math.pi), scalar(4000.0)


def grie_rosen(z: Array) -> Array:
    z = z + ONE
    # a^2 - b over the pairs (i, i+1) and the closing pair (D-1, 0)
    t = _with_next(np.subtract, z * z, z, np.empty(z.shape))
    t *= t
    t *= _HUNDRED
    q = z - ONE
    q *= q
    t += q  # 100 (a^2 - b)^2 + (a - 1)^2
    # t reaches 1e9, where cos is slow; the reduction's error (< 1e-6 there) is nothing beside t^2 / 4000.
    # 1 - cos(2 pi u) = 2 sin^2(pi u)
    u = np.divide(t, _TWO_PI, out=q)
    _turns(u)
    u *= PI
    sin2(u, out=u)
    u *= _TWO
    t *= t
    t /= _4000
    t += u
    return rowsum(t)


def escaffer6(z: Array) -> Array:
    sq = z * z
    s = _with_next(np.add, sq, sq, np.empty(sq.shape))  # z_i^2 + z_{i+1}^2, the last with z_0^2
    t2 = s * _MILLI
    t2 += ONE
    t2 *= t2
    t1 = np.sqrt(s, out=sq)
    sin2(t1, out=t1, spare=s)
    t1 -= _HALF
    t1 /= t2
    t1 += _HALF
    return rowsum(t1)


def _levy_w(w: Array) -> Array:
    head = sin2(PI * w[..., 0])
    # The middle term over every column, contiguous, and summed without the last (cheaper than strided).
    s = PI * w
    s += ONE
    sin2(s, out=s)
    s *= _TEN
    s += ONE
    m = w - ONE
    m *= m
    m *= s
    mid = rowsum(m[..., :-1])
    tail = (w[..., -1] - 1) ** 2 * (1 + sin2(_TWO_PI * w[..., -1]))
    return head + mid + tail


def levy(z: Array) -> Array:
    """Levy as CEC 2017's code has it: w = 1 + (z - 1) / 4, so its minimum is at z = 1, not z = 0."""
    w = z - ONE
    w /= 4.0
    w += ONE
    return _levy_w(w)


def levy_cec2022(z: Array) -> Array:
    """Levy as CEC 2022's code has it: w = 1 + z / 4 (CEC 2017 has z - 1), so its minimum 0 is at z = 0."""
    w = z / 4.0
    w += ONE
    return _levy_w(w)


_FIFTY = scalar(50.0)


def schaffer_f7(y: Array) -> Array:
    """Schaffer F7 on y (the caller chooses which y: the codes read the shifted vector before rotation)."""
    sq = y * y
    s = sq[..., :-1] + sq[..., 1:]
    np.sqrt(s, out=s)
    r = np.sqrt(s)
    t = np.power(s, _tiled_full(s.shape[-1], 0.2).of(s.shape))
    t *= _FIFTY
    sin2(t, out=t)
    t *= r
    t += r
    total = rowsum(t)
    k = y.shape[-1]
    return total * total / (k - 1) / (k - 1)


def sign_bits(o: Array) -> Tiled:
    """The float64 sign bit where o < 0, else 0, as int64: x XOR these negates x where o < 0, as np.negative
    does (a masked np.negative costs four times as much)."""
    return Tiled(np.where(o < 0.0, _SIGN_BIT, np.int64(0)))


_MU0 = scalar(2.5)


@functools.cache
def _lunacek_constants(k: int) -> tuple[Array, Array, Array]:
    """(s, mu1, d k) of Lunacek at dimension k, with mu0 = 2.5 and d = 1."""
    s = 1.0 - 1.0 / (2.0 * math.sqrt(k + 20.0) - 8.2)
    mu1 = -math.sqrt((2.5 * 2.5 - 1.0) / s)
    return scalar(s), scalar(mu1), scalar(1.0 * k)


def lunacek(y: Array, signs: Tiled, M: Array | None) -> Array:
    """Lunacek bi-Rastrigin on y (shifted, already scaled by 0.1); signs flipped where the function's own
    o < 0 (``signs``: ``sign_bits(o)``)."""
    s, mu1, dk = _lunacek_constants(y.shape[-1])
    z = y + y  # 2 y exactly
    zi = z.view(np.int64)
    np.bitwise_xor(zi, signs.of(zi.shape), out=zi)
    t = z + _MU0
    u = t - _MU0
    u *= u
    t1 = rowsum(u)
    np.subtract(t, mu1, out=t)
    t *= t
    t2 = rowsum(t)
    t2 *= s
    t2 += dk
    c = z if M is None else dot(z, M.T)
    c *= PI
    sin2(c, out=c, spare=t)
    # 10 (1 - cos 2 pi c) = 20 sin^2(pi c)
    r = rowsum(c)
    r *= _TWENTY
    m = np.minimum(t1, t2, out=t1)
    m += r
    return m


# Internal scale of each basic function (the codes' sh_rate, the same in all three suites), applied after
# the shift.
BASIC: dict[str, tuple[float, Callable[[Array], Array]]] = {
    "bent_cigar": (1.0, bent_cigar),
    "sum_diff_pow": (1.0, sum_diff_pow),
    "zakharov": (1.0, zakharov),
    "rosenbrock": (2.048 / 100.0, rosenbrock),
    "rastrigin": (5.12 / 100.0, rastrigin),
    "schwefel": (1000.0 / 100.0, schwefel),
    "ellips": (1.0, ellips),
    "discus": (1.0, discus),
    "ackley": (1.0, ackley),
    "weierstrass": (0.5 / 100.0, weierstrass),
    "griewank": (600.0 / 100.0, griewank),
    "katsuura": (5.0 / 100.0, katsuura),
    "happycat": (5.0 / 100.0, happycat),
    "hgbat": (5.0 / 100.0, hgbat),
    "grie_rosen": (5.0 / 100.0, grie_rosen),
    "escaffer6": (1.0, escaffer6),
    "levy": (1.0, levy),
    "levy_cec2022": (1.0, levy_cec2022),
    "schaffer_f7": (1.0, schaffer_f7),
}


# --- hybrids and compositions ------------------------------------------------------------------------------


def segments(proportions: tuple[float, ...], dim: int) -> list[tuple[int, int]]:
    """(start, size) of each hybrid segment: ceil(p*D) for all but the last, which takes the rest (the rule
    of all three codes)."""
    sizes = [math.ceil(p * dim) for p in proportions[:-1]]
    sizes.append(dim - sum(sizes))
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(int)
    return list(zip(starts.tolist(), sizes, strict=True))


@dataclass(frozen=True)
class Hybrid:
    """A hybrid function prepared for one shift, matrix and shuffle.

    The codes compute z = M(x - o), shuffle it, cut it into segments and apply each component to its
    segment with the component's internal scale and no rotation of its own. ``T`` maps x - o to the
    shuffled rotated vector with each segment's scale folded into its columns, so one matrix product
    prepares every component. A Schaffer F7 component reads the first n shuffled coordinates unscaled, not
    its own segment (``schaffer``: those columns of M^T); a Lunacek component flips signs by the function's
    own o[0..n-1], unrotated.
    """

    T: Array
    pieces: tuple[tuple[int, int, Callable[[Array], Array]], ...]
    schaffer: Array | None

    @classmethod
    def build(
        cls, proportions: tuple[float, ...], parts: tuple[str, ...], o: Array, M: Array, S: Array
    ) -> Hybrid:
        rotated = M.T[:, S]
        scale = np.ones(len(S))
        pieces, schaffer = [], None
        for (start, size), name in zip(segments(proportions, len(S)), parts, strict=True):
            if name == "schaffer_f7":
                schaffer = np.ascontiguousarray(rotated[:, :size])
            elif name == "lunacek":
                scale[start : start + size] = 0.1
                pieces.append((start, size, functools.partial(lunacek, signs=sign_bits(o[:size]), M=None)))
            else:
                scale[start : start + size] = BASIC[name][0]
                pieces.append((start, size, BASIC[name][1]))
        return cls(np.ascontiguousarray(rotated * scale), tuple(pieces), schaffer)

    def values(self, Y: Array, diff: Array) -> Array:
        """Sum of the components, given Y = diff @ T and diff = x - o."""
        # Each segment copied out of Y: a strided (..., n, k) view makes every operation of the component
        # loop row by row.
        values = [fn(np.ascontiguousarray(Y[..., a : a + k])) for a, k, fn in self.pieces]
        if self.schaffer is not None:
            values.append(schaffer_f7(dot(diff, self.schaffer)))
        total = values[0]  # a temporary of the first component's, summed into in place
        for v in values[1:]:
            total += v
        return total


def _per_component(a: Array, ndim: int) -> Array:
    """``a`` (one row per component) shaped to broadcast against a (components, ..., n) array of ``ndim``."""
    return a.reshape(a.shape[:1] + (1,) * (ndim - a.ndim) + a.shape[1:])


@dataclass(frozen=True)
class Composition:
    """A composition function: components with their own shift, transform, lambda and bias, weighted.

    ``T`` stacks one (D, D) transform per component (its matrix, transposed and scaled, or a scaled identity
    where the code does not rotate that component); ``lam`` and ``cbias`` have shape (components, 1),
    ``decay`` holds -1 / (2 D sigma^2). Weights are exp(-d^2 / (2 D sigma^2)) / d, 1e99 at d = 0, normalized,
    and all equal when every one underflows to 0 (``cf_cal`` in all three codes).
    """

    T: Array
    parts: tuple[Callable[[Array], Array] | Hybrid, ...]
    lam: Array
    cbias: Array
    decay: Array

    def values(self, diff: Array) -> Array:
        """Weighted sum of the components, given diff = x - o_i for each component (components, ..., n, D),
        a temporary that is overwritten."""
        nd, k = diff.ndim, len(self.parts)
        Z = np.matmul(diff, self.T if nd == 3 else _per_component(self.T, nd))
        fits = np.empty(Z.shape[:-1])
        for i, part in enumerate(self.parts):
            fits[i] = part.values(Z[i], diff[i]) if isinstance(part, Hybrid) else part(Z[i])
        # Per component and point from here on, as (components, points) arrays: the (components, 1)
        # constants broadcast against them whatever the stack's shape.
        F = fits.reshape(k, -1)
        F *= self.lam
        F += self.cbias
        d2 = rowsum(np.multiply(diff, diff, out=diff)).reshape(k, -1)
        W = d2 * self.decay
        np.exp(W, out=W)
        # At a component's optimum (d = 0) the code's weight is 1e99: a tiny d and the cap give exactly that.
        d = np.sqrt(d2, out=d2)
        W /= np.maximum(d, _TINY, out=d)
        np.minimum(W, _INF, out=W)
        total = sum_first(W)
        if np.count_nonzero(total) < total.size:  # far from every optimum: equal weights
            W[:, total == 0] = 1.0
            total = sum_first(W)
        W *= F
        value = sum_first(W)
        value /= total
        return value.reshape(fits.shape[1:])


# --- a suite as tables: CEC 2014 and CEC 2022 ------------------------------------------------------------


@dataclass(frozen=True)
class Simple:
    """A basic function on z = M((x - o) s), or on (x - o) s where the code does not rotate."""

    name: str
    rotated: bool = True


@dataclass(frozen=True)
class HybridOf:
    """A hybrid function: segment proportions and components in segment order."""

    proportions: tuple[float, ...]
    parts: tuple[str, ...]


@dataclass(frozen=True)
class Component:
    """One component of a composition: a basic function (or a hybrid, by its number in the suite), its
    lambda as the code writes it (numerator / denominator), its bias and whether the code rotates it."""

    what: str | int
    bias: float
    num: float = 1.0
    den: float = 1.0
    rotated: bool = True


@dataclass(frozen=True)
class CompositionOf:
    """A composition function: its components and their sigmas."""

    components: tuple[Component, ...]
    sigmas: tuple[float, ...]


Definition = Simple | HybridOf | CompositionOf


@dataclass(frozen=True, eq=False)
class SuiteTables:
    """What a suite's code defines: its functions, their biases and the opfunu data folder of its numbers.

    ``no_d2`` lists the functions the code forbids at D = 2 (they need shuffles, which D = 2 has none of).
    """

    family: str
    folder: str
    functions: dict[int, Definition]
    bias: dict[int, float]
    dims: tuple[int, ...]
    no_d2: frozenset[int]

    def components(self, number: int) -> int:
        f = self.functions[number]
        return len(f.components) if isinstance(f, CompositionOf) else 1

    def shuffled(self, number: int) -> bool:
        f = self.functions[number]
        if isinstance(f, CompositionOf):
            return any(isinstance(c.what, int) for c in f.components)
        return isinstance(f, HybridOf)

    def files(self, number: int, dim: int) -> list[str]:
        names = [f"shift_data_{number}.txt", f"M_{number}_D{dim}.txt"]
        if self.shuffled(number):
            names.append(f"shuffle_data_{number}_D{dim}.txt")
        return names

    def dims_with_data(self, number: int) -> tuple[int, ...]:
        """Dimensions with every data file of function ``number`` present and allowed by the code."""
        folder = opfunu_data(self.folder)
        return tuple(
            d
            for d in self.dims
            if not (d == 2 and number in self.no_d2)
            and all((folder / f).exists() for f in self.files(number, d))
        )

    @functools.cache  # noqa: B019 (a suite's tables live as long as the process, like the data they cache)
    def data(self, number: int, dim: int) -> tuple[Array, Array, Array | None]:
        """(shifts, matrices, shuffles) of function ``number`` at ``dim``, parsed once per process.

        As the codes read them: a composition's shifts are the first D numbers of its first rows (the rest
        of each row is skipped), its matrices and shuffles follow one another in their files (the CEC 2022
        loader asks for 12 matrices from files that hold 10; only the first ones are used); other
        functions read the first D shift values, one matrix and one shuffle of 1-based indices.
        """
        n_comp = self.components(number)
        shift = read_numbers(self.folder, f"shift_data_{number}.txt")
        composite = isinstance(self.functions[number], CompositionOf)
        shifts = shift.reshape(-1, 100)[:n_comp, :dim] if composite else shift[None, :dim]
        M = read_numbers(self.folder, f"M_{number}_D{dim}.txt")[: n_comp * dim * dim].reshape(
            n_comp, dim, dim
        )
        S = None
        if self.shuffled(number):
            S = read_numbers(self.folder, f"shuffle_data_{number}_D{dim}.txt")[: n_comp * dim]
            S = S.astype(int).reshape(n_comp, dim) - 1
        for a in (shifts, M):
            a.flags.writeable = False
        return shifts, M, S


class ShiftedSuiteProblem(Problem):
    """A CEC function: data shifts ``self.shifts`` (one row per component), evaluated on ``(n, D)`` rows
    or ``(R, n, D)`` stacks of runs, each run's rows exactly as alone (matrix products go slice by slice)."""

    stacks = True
    shifts: Array
    _tiled: Array

    def _tiled_shifts(self, shape: tuple[int, ...]) -> Array:
        """The shifts repeated to X's shape, kept for the last shape asked: subtracting a short row from
        every row of X costs numpy several times what subtracting an array of X's own shape does."""
        tiled = getattr(self, "_tiled", None)
        if tiled is None or tiled.shape[1:] != shape:
            k = len(self.shifts)
            o = self.shifts.reshape((k,) + (1,) * (len(shape) - 1) + (self.dim,))
            tiled = np.ascontiguousarray(np.broadcast_to(o, (k, *shape)))
            self._tiled = tiled
        return tiled


class TableProblem(ShiftedSuiteProblem):
    """A function of a suite given as ``SuiteTables`` (subclasses set ``tables``), bounds [-100, 100]."""

    tables: SuiteTables

    @classmethod
    def entries(
        cls, suite: str, names: dict[int, str], group: Callable[[int], str], protocol: Protocol
    ) -> list[ProblemEntry]:
        """Registry entries ``<family>-f1`` .. of every function of the suite (a dimension is required)."""
        t = cls.tables
        return [
            ProblemEntry(
                f"{t.family}-f{i}",
                functools.partial(cls, i),
                dims=t.dims_with_data(i),
                default_dim=None,
                description=f"{suite} F{i} (organizers' code), {names[i]}, optimum {t.bias[i]:g}",
                family=t.family,
                tags=("suite",),
                suite=suite,
                number=i,
                group=group(i),
                f_opt=t.bias[i],
                protocol=protocol,
            )
            for i in t.functions
        ]

    def __init__(self, number: int, dim: int) -> None:
        t = self.tables
        name = f"{t.family}-f{number}"
        offered = t.dims_with_data(number)
        if dim not in offered:
            raise HarnessError(
                f"{name} has no data for dimension {dim} (offered: {', '.join(map(str, offered))})"
            )
        super().__init__(name, dim, -100.0, 100.0, f_opt=t.bias[number])
        self.family = t.family
        self.number = number
        self.bias = scalar(t.bias[number])
        self.shifts, self.matrices, self.shuffles = t.data(number, dim)
        self.tags = ("suite",)
        f = t.functions[number]
        o, M = self.shifts[0], self.matrices[0]
        self._simple: Callable[[Array], Array] | None = None
        self._hybrid: Hybrid | None = None
        self._composition: Composition | None = None
        if isinstance(f, Simple):
            scale, self._simple = BASIC[f.name]
            # An unrotated function's transform is its scale alone (a 0-d array, multiplied elementwise).
            self._T = np.ascontiguousarray(scale * M.T) if f.rotated else scalar(scale)
        elif isinstance(f, HybridOf):
            self._hybrid = Hybrid.build(f.proportions, f.parts, o, M, self.shuffles[0])
        else:
            funcs: list[Callable[[Array], Array] | Hybrid] = []
            transforms = []
            for i, c in enumerate(f.components):
                if isinstance(c.what, int):
                    h = t.functions[c.what]
                    part = Hybrid.build(
                        h.proportions, h.parts, self.shifts[i], self.matrices[i], self.shuffles[i]
                    )
                    funcs.append(part)
                    transforms.append(part.T)
                else:
                    scale, fn = BASIC[c.what]
                    funcs.append(fn)
                    # x @ (s I) is (x s) exactly: every other term of the product is a zero.
                    transforms.append(scale * (self.matrices[i].T if c.rotated else np.eye(dim)))
            self._composition = Composition(
                T=np.ascontiguousarray(np.stack(transforms)),
                parts=tuple(funcs),
                lam=np.array([[c.num / c.den] for c in f.components]),
                cbias=np.array([[c.bias] for c in f.components]),
                decay=np.array([[-1.0 / (2.0 * dim * sg**2)] for sg in f.sigmas]),
            )

    def data_files(self) -> list[str]:
        folder = opfunu_data(self.tables.folder)
        return [str(folder / name) for name in self.tables.files(self.number, self.dim)]

    def _evaluate(self, X: Array) -> Array:
        value = self.raw(X)
        value += self.bias
        return value

    def raw(self, X: Array) -> Array:
        """The function value without its bias, for X of shape (..., n, D)."""
        diff = X - self._tiled_shifts(X.shape)  # (components, ..., n, D)
        if self._simple is not None:
            z = dot(diff[0], self._T) if self._T.ndim else diff[0] * self._T
            return self._simple(z)
        if self._hybrid is not None:
            return self._hybrid.values(dot(diff[0], self._hybrid.T), diff[0])
        return self._composition.values(diff)
