"""One torch thread for the deep learners' tests: their networks are tiny, and threads only contend
on a shared machine. The previous setting is restored after each test."""

import pytest
import torch


@pytest.fixture(autouse=True)
def one_torch_thread():
    previous = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(previous)
