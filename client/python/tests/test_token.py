"""A daemon started with --token-file: the client sends the bearer token."""

import pytest

from lfdemd_process import Daemon

import lfdem_client

TOKEN = "py-client-test-token-5f1c"


@pytest.fixture(scope="module")
def guarded(tmp_path_factory):
    from conftest import _need_binary
    _need_binary()
    d = Daemon(str(tmp_path_factory.mktemp("lfdemd-token")), ["--workers", "1"],
               token=TOKEN).start()
    yield d
    d.stop()


def test_without_the_token_every_read_is_a_401(guarded):
    with pytest.raises(lfdem_client.ApiError) as e:
        lfdem_client.Client(guarded.url).jobs()
    assert e.value.status == 401
    with pytest.raises(lfdem_client.ApiError) as e:
        lfdem_client.Client(guarded.url, token="wrong").jobs()
    assert e.value.status == 401


def test_with_the_token_a_run_goes_through(guarded, tiny_spec):
    c = lfdem_client.Client(guarded.url, token=TOKEN)
    job = c.submit(tiny_spec()).wait(progress=False, timeout=120)
    assert job.state == "completed"
    assert len(job.timeseries(["eta_r"], kind="lists")["eta_r"]) == 31
    # The same through the token file, as lfdemctl reads it.
    by_file = lfdem_client.Client(guarded.url, token_file=guarded.workdir + "/token")
    assert by_file.job(job.id).state == "completed"
