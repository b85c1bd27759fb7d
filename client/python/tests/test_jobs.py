"""Jobs through the client against a real lfdemd: submit, wait, series, result, events,
pause/resume, extend."""

import math
import time

import pytest

import lfdem_client


def test_submit_wait_and_read_the_series(client, tiny_spec):
    job = client.submit(tiny_spec(), name="py-submit")
    assert job.id.startswith("j-")
    assert job.doc["name"] == "py-submit"
    assert job.wait(progress=False, timeout=120) is job
    assert job.state == "completed"
    assert job.status == "completed"  # a fresh GET agrees

    everything = job.timeseries(kind="lists")
    # Every column the contract names, in its order.
    assert list(everything) == client.contract.columns
    strain = everything["strain"]
    assert len(strain) == 31  # rows at 0, 0.01, ..., 0.3
    assert strain[0] == 0.0 and abs(strain[-1] - 0.3) < 1e-12
    assert all(b > a for a, b in zip(strain, strain[1:]))

    two = job.timeseries(["strain", "eta_r"], kind="lists")
    assert list(two) == ["strain", "eta_r"]
    assert two["eta_r"] == everything["eta_r"]

    # /result's steady mean is the mean of the rows past discard_strain.
    res = job.result()
    window = [e for s, e in zip(strain, everything["eta_r"]) if s >= 0.05 - 1e-12]
    q = res["quantities"]["eta_r"]
    assert q["samples"] == len(window)
    assert math.isclose(q["mean"], sum(window) / len(window), rel_tol=1e-12)


def test_timeseries_kinds(client, tiny_spec):
    job = client.submit(tiny_spec()).wait(progress=False, timeout=120)
    lists = job.timeseries(["strain", "eta_r"], kind="lists")
    np = pytest.importorskip("numpy")
    arrays = job.timeseries(["strain", "eta_r"], kind="numpy")
    assert isinstance(arrays["eta_r"], np.ndarray)
    assert arrays["eta_r"].tolist() == lists["eta_r"]
    pd = pytest.importorskip("pandas")
    frame = job.timeseries(["strain", "eta_r"])  # auto: pandas when installed
    assert isinstance(frame, pd.DataFrame)
    assert list(frame.columns) == ["strain", "eta_r"]
    assert frame["eta_r"].tolist() == lists["eta_r"]
    with pytest.raises(ValueError):
        job.timeseries(kind="excel")


def test_events_follow_to_the_end(client, tiny_spec):
    job = client.submit(tiny_spec())
    events = list(client.follow(job.id))
    names = [e for e, _ in events]
    assert names[-1] == "end"
    progress = [d for e, d in events if e == "progress"]
    assert progress and all(d["id"] == job.id for d in progress)
    assert job.refresh()["state"] == "completed"


def _pause_then_resume(client, tiny_spec, settle):
    """Pauses a 3-strain run once it passed strain 0.2, resumes it after ``settle`` s, and
    returns the strain column at its end."""
    spec = tiny_spec(strain=3.0, output__every_strain=0.02, output__checkpoint_every_strain=0.2,
                     configuration__generate__particles=60)
    job = client.submit(spec)
    deadline = time.monotonic() + 60
    while job.status != "running" or (job.doc["progress"].get("strain") or 0) < 0.2:
        assert time.monotonic() < deadline, job.doc
        time.sleep(0.05)
    job.pause()
    job.wait(progress=False, timeout=60)
    assert job.state == "paused"
    assert 0 < job.doc["progress"]["strain"] < 3.0
    assert "resume" in client.contract.actions_from("paused")
    with pytest.raises(lfdem_client.ApiError) as e:
        job.pause()  # paused cannot pause again
    assert e.value.status == 409
    time.sleep(settle)
    job.resume()
    assert job.state in ("queued", "running")
    job.wait(progress=False, timeout=180)
    assert job.state == "completed"
    return job.timeseries(["strain"], kind="lists")["strain"]


def _continuous(strain):
    # No gap and no duplicate across the pause: 0, 0.02, ..., 3.0.
    assert len(strain) == 151
    assert all(abs((b - a) - 0.02) < 1e-9 for a, b in zip(strain, strain[1:]))


def test_pause_and_resume_continue_the_same_series(client, tiny_spec):
    # Resumed after the worker's 5 s stop grace (kStopGraceSeconds), when it has surely let go.
    _continuous(_pause_then_resume(client, tiny_spec, settle=6.0))


# lfdemd reports "paused" as soon as the pause is asked (JobService::pause sets the state,
# then asks the worker), while the worker runs on for up to its 5 s grace and checkpoints
# later; a resume at once lets a second worker claim the job beside the first, and the rows
# interleave (0.2, 0.38, 0.22, 0.4, ...). Not strict: it is a race, and could pass by luck.
@pytest.mark.xfail(reason="lfdemd: a job reads paused before its worker stopped")
def test_resume_right_after_the_pause_continues_the_same_series(client, tiny_spec):
    _continuous(_pause_then_resume(client, tiny_spec, settle=0.0))


def test_extend_a_completed_job(client, tiny_spec):
    job = client.submit(tiny_spec()).wait(progress=False, timeout=120)
    job.extend(0.4)
    assert job.state == "queued"
    job.wait(progress=False, timeout=120)
    assert job.state == "completed"
    strain = job.timeseries(["strain"], kind="lists")["strain"]
    assert len(strain) == 41 and abs(strain[-1] - 0.4) < 1e-12
    with pytest.raises(lfdem_client.ApiError) as e:
        job.extend(0.1)  # less than reached
    assert e.value.status == 400 and e.value.field == "strain"


def test_cancel_and_listing(client, tiny_spec):
    job = client.submit(tiny_spec(strain=50.0))
    job.cancel()
    assert job.state == "cancelled"
    assert job.wait(progress=False, timeout=30).state == "cancelled"
    ids = [j.id for j in client.jobs(limit=2)]  # pages of two, all of them
    assert job.id in ids and len(ids) == len(set(ids))
    assert job.id in [j.id for j in client.jobs(state="cancelled")]


def test_msd_and_download(client, tiny_spec, tmp_path):
    job = client.submit(tiny_spec()).wait(progress=False, timeout=120)
    msd = job.msd()
    assert msd["id"] == job.id
    assert len(msd["strain"]) == 31
    assert set(msd["species"]) == {"small", "large"}
    path = job.download("results.h5", str(tmp_path / "results.h5"))
    with open(path, "rb") as f:
        assert f.read(8) == b"\x89HDF\r\n\x1a\n"
    pytest.importorskip("h5py")
    eta = job.timeseries(["eta_r"], kind="lists")["eta_r"]
    with job.open_results(str(tmp_path / "again.h5")) as f:
        assert f["timeseries/eta_r"][()].tolist() == eta  # the same numbers, bit for bit
