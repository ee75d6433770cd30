"""Shared fixtures: every device test runs on the CPU and, when present, on CUDA."""

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TESTS = Path(__file__).resolve().parent
for path in (ROOT, TESTS):  # the packages of this checkout; the shared helpers (helpers.py, reference/)
    if str(path) not in sys.path:
        sys.path.insert(0, str(path))
os.environ.setdefault("MPLBACKEND", "Agg")


def _cuda_available() -> bool:
    try:
        import warp as wp

        from sphwarp.device import init_warp

        init_warp()
        return wp.get_cuda_device_count() > 0
    except Exception:
        return False


CUDA = _cuda_available()
DEVICES = ["cpu"] + (["cuda:0"] if CUDA else [])


@pytest.fixture(params=DEVICES)
def device(request):
    return request.param


def pytest_collection_modifyitems(config, items):
    skip = pytest.mark.skip(reason="needs a CUDA device")
    for item in items:
        if "gpu" in item.keywords and not CUDA:
            item.add_marker(skip)


from helpers import assign_state, base_tank, one_error_line, sphwarp_cli  # noqa: E402,F401  (`from conftest import ...` still works)
