"""robots.jit: a kernel's cache key follows every kernel source file, not only its own."""

from pathlib import Path

import pytest

from robots import jit


def _tree(root: Path) -> None:
    (root / "robots").mkdir(parents=True)
    (root / "taskqp").mkdir()
    (root / "robots" / "kernel.py").write_text("from robots.jit import njit\n")
    (root / "taskqp" / "plain.py").write_text("x = 1\n")


def test_digest_follows_kernel_files_only(tmp_path: Path) -> None:
    _tree(tmp_path)
    packages = ("robots", "taskqp")
    before = jit.kernel_sources_digest(tmp_path, packages)
    (tmp_path / "taskqp" / "plain.py").write_text("x = 2\n")  # not a kernel file
    assert jit.kernel_sources_digest(tmp_path, packages) == before
    (tmp_path / "robots" / "kernel.py").write_text("from robots.jit import njit\n# edited\n")
    edited = jit.kernel_sources_digest(tmp_path, packages)
    assert edited != before
    (tmp_path / "taskqp" / "new_kernel.py").write_text("njit\n")  # a kernel file added
    assert jit.kernel_sources_digest(tmp_path, packages) != edited


@pytest.mark.skipif(not jit.AVAILABLE, reason="numba is not installed")
def test_taskqp_kernels_are_keyed_on_the_sources_digest() -> None:
    from taskqp.solvers.stpik import kernels, tree_kernel

    for dispatcher in (kernels._damping, tree_kernel._solve_step):
        stamp = dispatcher._cache._impl.locator.get_source_stamp()
        assert isinstance(stamp, tuple) and stamp[1] == jit.SOURCES_DIGEST


@pytest.mark.skipif(not jit.AVAILABLE, reason="numba is not installed")
def test_borrow_drops_the_owner_and_keep_alive_holds_it() -> None:
    import numpy as np

    @jit.njit
    def borrowed_sum(a):  # a local owner, borrowed, summed through views, then released
        owner = a * 2.0
        view = jit.borrow(owner)
        total = 0.0
        for i in range(view.shape[0]):
            total += view[i:][0]
        jit.keep_alive(owner)
        return total

    @jit.njit
    def returned(a):
        return jit.borrow(a)[1:]

    a = np.arange(5.0)
    assert borrowed_sum(a) == 20.0
    view = returned(a)  # what the kernels must never do: the result has no owner
    assert view.base is None and not view.flags.owndata
    assert np.array_equal(view, a[1:])


@pytest.mark.skipif(not jit.AVAILABLE, reason="numba is not installed")
def test_borrow_all_borrows_the_arrays_of_a_tuple() -> None:
    import numpy as np

    @jit.njit
    def returned(values):  # what the kernels must never do, to see the result: no owner
        return jit.borrow_all(values)

    a, b = np.arange(3.0), np.ones((2, 2), dtype=np.int64)
    x, n, y, pair = returned((a, 7, b, (1.5, 2.5)))
    assert x.base is None and y.base is None  # borrowed: no owner
    assert np.array_equal(x, a) and np.array_equal(y, b) and n == 7 and pair == (1.5, 2.5)
