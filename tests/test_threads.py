"""BLAS thread control: both pools limited inside the kernels, restored after, overridable."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from indicial import presets, simulate
from indicial._support import threads as _threads


def pools():
    return [p["num_threads"] for p in _threads.info()]


def test_the_controller_sees_numpy_and_scipy_pools():
    files = [p["filepath"] for p in _threads.info()]
    assert any("numpy" in f for f in files) and any("scipy" in f for f in files)


def test_limited_sets_one_thread_in_every_pool_and_restores():
    before = pools()
    with _threads.limited():
        assert pools() == [1] * len(before)
        with _threads.limited():  # nested: one application
            assert pools() == [1] * len(before)
        assert pools() == [1] * len(before)
    assert pools() == before


def test_the_user_overrides_the_setting():
    before = pools()
    assert _threads.get_blas_threads() == 1
    with _threads.blas_threads(None):
        with _threads.limited():
            assert pools() == before  # left alone
    with _threads.blas_threads(2):
        with _threads.limited():
            assert all(1 <= t <= 2 for t in pools())
    assert _threads.get_blas_threads() == 1
    previous = _threads.set_blas_threads(3)
    assert previous == 1 and _threads.get_blas_threads() == 3
    _threads.set_blas_threads(previous)


@pytest.mark.parametrize("text, value", [("1", 1), ("4", 4), ("off", None), ("0", None),
                                         ("none", None)])
def test_environment_variable(text, value):
    assert _threads._parse(text, _threads.ENV) == value


@pytest.mark.parametrize("bad", ["two", -1, 1.5, True])
def test_bad_settings_are_refused(bad):
    with pytest.raises(ValueError, match="positive integer"):
        _threads.set_blas_threads(bad)


def test_concurrent_threads_restore_the_pools():
    """The first thread in limits, the last out restores (never left at one thread)."""
    before = pools()
    barrier = threading.Barrier(4)

    def work():
        with _threads.limited():
            barrier.wait()
            np.linalg.eigvals(np.eye(20))

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert pools() == before


def test_results_do_not_depend_on_the_setting():
    args = (presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, 11.0, 1.25, 2.0, 1e-3,
            (0.0, 0.01, 0.0, 0.0))
    a = simulate(*args)
    with _threads.blas_threads(None):
        b = simulate(*args)
    np.testing.assert_allclose(a.alpha, b.alpha, rtol=0, atol=1e-14)


def test_a_stream_holds_one_limit_until_it_ends_or_is_closed():
    from indicial import stream

    before = pools()
    s = stream(presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, 11.0, 1.25, 2.0, 1e-3,
               (0.0, 0.01, 0.0, 0.0), chunk=256)
    next(s)
    assert pools() == [1] * len(before)  # no switching back and forth between chunks
    s.close()
    assert pools() == before
    for _ in stream(presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, 11.0, 1.25, 0.5,
                    1e-3, (0.0, 0.01, 0.0, 0.0), chunk=128):
        pass
    assert pools() == before
