"""Refusals and failures as lfdem_client.ApiError."""

import socket

import pytest

import lfdem_client


def test_a_bad_spec_is_a_400_naming_its_field(client, tiny_spec):
    before = len(client.jobs())
    with pytest.raises(lfdem_client.ApiError) as e:
        client.submit(tiny_spec(control={"stress": -1.0}))
    err = e.value
    assert err.status == 400
    assert err.field == "control.stress"
    assert err.title == "Invalid field"
    assert err.detail  # the reason in words
    assert err.type == "/problems/invalid-field"
    assert "control.stress" in str(err) and "400" in str(err)
    assert len(client.jobs()) == before  # nothing stored


def test_an_unknown_column_is_a_400_on_columns(client, tiny_spec):
    job = client.submit(tiny_spec()).wait(progress=False, timeout=120)
    with pytest.raises(lfdem_client.ApiError) as e:
        job.timeseries(["etar"])
    assert e.value.status == 400 and e.value.field == "columns"
    assert "etar" in e.value.detail


def test_an_unknown_job_is_a_404(client):
    with pytest.raises(lfdem_client.ApiError) as e:
        client.job("j-999999")
    assert e.value.status == 404 and e.value.field is None


def test_an_unreachable_daemon_has_status_none_and_the_url():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()  # nothing listens there now
    url = "http://127.0.0.1:%d" % port
    c = lfdem_client.Client(url, timeout=5)
    with pytest.raises(lfdem_client.ApiError) as e:
        c.submit({"strain": 1})
    assert e.value.status is None
    assert url in str(e.value)
    assert "connection refused" in str(e.value)
