"""Particle snapshots through the contract's snapshot routes (skipped where the daemon's
contract has none)."""

import pytest


def test_snapshots_of_a_run(client, tiny_spec):
    c = client.contract
    for op in ("listJobSnapshots", "getJobSnapshot"):
        if not c.has_route(op):
            pytest.skip("the daemon's contract has no route %s" % op)
    if "output.snapshot_every_strain" not in c.spec_keys:
        pytest.skip("the daemon's spec has no output.snapshot_every_strain")
    job = client.submit(tiny_spec(output__snapshot_every_strain=0.1)).wait(
        progress=False, timeout=120)
    assert job.state == "completed"
    snaps = job.snapshots()
    assert len(snaps) >= 3  # strain 0.1, 0.2, 0.3 at least
    k = snaps[-1].get("index", len(snaps) - 1) if isinstance(snaps[-1], dict) else len(snaps) - 1
    frame = job.snapshot(k)
    assert len(frame["particles"]["radius"]) == 40
    assert len(frame["particles"]["position"]) == 40
    assert abs(frame["strain"] - 0.3) < 1e-9
