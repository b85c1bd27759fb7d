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


def test_snapshots_h5_downloads_with_every_frame(client, tiny_spec, tmp_path):
    """snapshots.h5 through the files route (a 404 before issue 18's walk-through), linked from
    the job document: every frame the snapshot routes list, read back with h5py."""
    h5py = pytest.importorskip("h5py")
    if "output.snapshot_every_strain" not in client.contract.spec_keys:
        pytest.skip("the daemon's spec has no output.snapshot_every_strain")
    job = client.submit(tiny_spec(output__snapshot_every_strain=0.1)).wait(
        progress=False, timeout=120)
    assert job.state == "completed"
    assert job.doc["links"]["snapshots_file"].endswith("/files/snapshots.h5")
    path = job.download("snapshots.h5", str(tmp_path / "snapshots.h5"))
    with h5py.File(path, "r") as f:
        frames = f["frames"]
        strains = [frames["%06d" % k].attrs["strain"] for k in range(int(frames.attrs["count"]))]
        assert f.attrs["job_id"] in (job.id, job.id.encode())
    listed = [s["strain"] for s in job.snapshots()]
    assert strains == listed
