"""The client reads the daemon's contract instead of keeping its own paths and states."""

import os
import re

import pytest

import lfdem_client

PACKAGE = os.path.dirname(lfdem_client.__file__)


def test_the_package_writes_no_route_path_but_the_contracts():
    found = []
    for name in sorted(os.listdir(PACKAGE)):
        if name.endswith(".py"):
            with open(os.path.join(PACKAGE, name), encoding="utf-8") as f:
                for m in re.finditer(r"[\"'](/(?:v1|healthz|metrics)[^\"']*)[\"']", f.read()):
                    found.append((name, m.group(1)))
    assert found == [("contract.py", "/v1/contract")]


def test_states_and_routes_come_from_the_daemon(client):
    c = client.contract
    for op in ("submitJob", "getJob", "pauseJob", "createSweep", "fitJamming"):
        assert c.has_route(op)
    assert c.path("getJob", id="j-000001") == "/v1/jobs/j-000001"
    assert c.path("getJobFile", id="j-1", name="a b") == "/v1/jobs/j-1/files/a%20b"
    assert c.follower_stops("completed") and c.follower_stops("paused")
    assert not c.follower_stops("running")
    assert c.ended_badly("failed") and not c.ended_badly("completed")
    assert "eta_r" in c.columns and "control.stress" in c.spec_keys
    with pytest.raises(KeyError, match="no route noSuchOperation"):
        c.route("noSuchOperation")


def test_the_package_version_is_the_projects():
    want = os.environ.get("LFDEM_PROJECT_VERSION")
    if not want:
        pytest.skip("LFDEM_PROJECT_VERSION not set (ctest sets it from CMake's project())")
    assert lfdem_client.__version__ == want


def test_the_package_is_the_installed_one():
    # ctest pip-installs client/python into a venv and runs these tests from there.
    venv = os.environ.get("LFDEM_EXPECT_INSTALLED")
    if not venv:
        pytest.skip("LFDEM_EXPECT_INSTALLED not set (run from tests/python/run.sh)")
    assert os.path.realpath(PACKAGE).startswith(os.path.realpath(venv) + os.sep)
