"""Fixtures: a real lfdemd per test module (lfdemd_process.Daemon) and tiny run specs."""

import copy
import os

import pytest

from lfdemd_process import Daemon, lfdemd_binary

import lfdem_client


def _need_binary():
    if lfdemd_binary() is None:
        message = "no lfdemd binary (set LFDEM_LFDEMD or build build/lfdemd)"
        if os.environ.get("CI"):
            pytest.fail("CI is set but there is " + message)
        pytest.skip(message)


@pytest.fixture(scope="module")
def daemon(tmp_path_factory):
    _need_binary()
    d = Daemon(str(tmp_path_factory.mktemp("lfdemd")), ["--workers", "2"]).start()
    yield d
    d.stop()


@pytest.fixture
def client(daemon):
    return lfdem_client.Client(daemon.url)


TINY = {
    "configuration": {"generate": {"particles": 40, "phi": 0.5, "size_ratio": 1.4,
                                   "large_fraction": 0.5, "seed": 3}},
    "control": {"stress": 1.0},
    "strain": 0.3,
    "output": {"every_strain": 0.01, "checkpoint_every_strain": 1.0},
    "analysis": {"discard_strain": 0.05},
}


@pytest.fixture
def tiny_spec():
    """A 40-particle run of 0.3 strain units, rows every 0.01 (about a second)."""
    def make(**changes):
        spec = copy.deepcopy(TINY)
        for path, value in changes.items():
            node = spec
            keys = path.split("__")
            for k in keys[:-1]:
                node = node.setdefault(k, {})
            node[keys[-1]] = value
        return spec
    return make
