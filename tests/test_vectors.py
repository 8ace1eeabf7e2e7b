"""renderer/vectors.py: `cross3` is `np.cross` bit for bit, so the bases built on it are the same matrices."""
import numpy as np

from renderer.vectors import cross3


def _pairs():
    rng = np.random.default_rng(7)
    for k in range(2000):
        scale = 10.0 ** rng.integers(-300, 300, size=2)
        a, b = rng.standard_normal(3) * scale[0], rng.standard_normal(3) * scale[1]
        if k % 5 == 0:
            a[k % 3] = 0.0                  # signed zeros in the products
        if k % 7 == 0:
            b[k % 3] = -0.0
        yield a, b
    # Overflow to infinity, and infinity minus infinity.
    yield np.array([1e300, 1e300, 0.0]), np.array([1e300, -1e300, 1.0])
    yield np.array([np.inf, 1.0, 2.0]), np.array([np.inf, 3.0, 4.0])


def test_cross3_is_np_cross_bit_for_bit():
    for a, b in _pairs():
        with np.errstate(all="ignore"):
            want = np.cross(a, b)
        got = cross3(a, b)
        assert got.dtype == want.dtype and got.shape == (3,)
        assert np.array_equal(got, want, equal_nan=True), (a, b)
        assert np.array_equal(np.signbit(got), np.signbit(want)), (a, b)      # -0.0 stays -0.0


def test_cross3_takes_tuples_and_ints():
    assert cross3((1, 0, 0), (0, 1, 0)).tolist() == [0.0, 0.0, 1.0]
