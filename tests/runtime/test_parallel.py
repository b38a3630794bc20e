"""map_frames keeps the input order in worker processes; one_torch_thread restores the thread count."""

from __future__ import annotations

import os
import time

import pytest
import torch

from lerojd.runtime.parallel import map_frames
from lerojd.runtime.threads import one_torch_thread


def _square_after_a_pause(x: int) -> tuple[int, int]:
    time.sleep(0.05 * (5 - x))  # the first items finish last
    return x * x, os.getpid()


def test_results_keep_the_input_order_with_several_workers():
    out = map_frames(_square_after_a_pause, range(5), workers=2)
    assert [v for v, _ in out] == [0, 1, 4, 9, 16]
    assert all(pid != os.getpid() for _, pid in out)  # computed in worker processes


def test_two_items_and_two_workers_run_in_workers_one_worker_in_process():
    assert all(pid != os.getpid() for _, pid in map_frames(_square_after_a_pause, [3, 4], workers=2))
    assert [r for r in map_frames(_square_after_a_pause, [3, 4], workers=1)] == [(9, os.getpid()), (16, os.getpid())]
    assert map_frames(_square_after_a_pause, [], workers=4) == []


@pytest.fixture
def two_threads():
    before = torch.get_num_threads()
    torch.set_num_threads(2)
    yield
    torch.set_num_threads(before)


def test_one_torch_thread_inside_the_block_and_the_old_count_after(two_threads):
    with one_torch_thread():
        assert torch.get_num_threads() == 1
    assert torch.get_num_threads() == 2


def test_the_thread_count_is_restored_after_an_exception(two_threads):
    with pytest.raises(KeyError):
        with one_torch_thread():
            raise KeyError("boom")
    assert torch.get_num_threads() == 2
