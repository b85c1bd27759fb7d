"""wait() without an event stream: a daemon that allows none (--max-watchers 0) answers the
stream with 503, and the client polls instead."""

import pytest

from lfdemd_process import Daemon

import lfdem_client


@pytest.fixture(scope="module")
def no_streams(tmp_path_factory):
    from conftest import _need_binary
    _need_binary()
    d = Daemon(str(tmp_path_factory.mktemp("lfdemd-nostream")),
               ["--workers", "1", "--max-watchers", "0"]).start()
    yield d
    d.stop()


def test_wait_polls_when_the_stream_is_refused(no_streams, tiny_spec):
    c = lfdem_client.Client(no_streams.url)
    job = c.submit(tiny_spec(strain=1.5))  # still running when wait() starts
    with pytest.raises(lfdem_client.ApiError) as e:
        next(iter(job.events()))
    assert e.value.status == 503
    assert job.status in ("queued", "running")
    assert job.wait(progress=False, timeout=120, poll=0.2).state == "completed"
    assert len(job.timeseries(["strain"], kind="lists")["strain"]) == 151
