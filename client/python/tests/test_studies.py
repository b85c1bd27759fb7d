"""A jamming study through the client: submitted, followed to its stop, its decisions and fits."""

import time

import pytest

import lfdem_client


def test_a_jamming_study_stops_and_says_why(client, tiny_spec):
    body = {"base": tiny_spec(), "phi_range": [0.45, 0.6],
            "windows": {"frictionless": [0.2, 0.5], "frictional": [20, 80]},
            "target_error": 0.002, "budget_core_hours": 0.002}
    study = client.submit_jamming_study(body)
    assert study["id"].startswith("st-") and study["state"] == "running"
    assert [d["action"] for d in study["decisions"]] == ["add_phi"] * 6
    deadline = time.time() + 300
    while study["state"] == "running" and time.time() < deadline:
        time.sleep(0.5)
        study = client.study(study["id"])
    assert study["state"] == "stopped" and study["stopped"] in ("target", "budget")
    assert study["core_hours"] > 0
    assert all(d["job_id"] and d["reason"] for d in study["decisions"])
    assert set(study["fits"]) == {"frictionless", "frictional"}
    assert any(s["id"] == study["id"] for s in client.studies())
    # The sweep it ran in is an ordinary sweep.
    assert client.sweep(study["sweep"]).id == study["sweep"]


def test_a_bad_study_names_the_field(client, tiny_spec):
    with pytest.raises(lfdem_client.ApiError) as e:
        client.submit_jamming_study({"base": tiny_spec(), "phi_range": [0.6, 0.5],
                                     "windows": {"frictionless": [0.2, 0.5],
                                                 "frictional": [20, 80]},
                                     "target_error": 0.002, "budget_core_hours": 0.01})
    assert e.value.field == "phi_range"
