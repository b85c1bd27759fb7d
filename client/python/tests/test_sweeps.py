"""Sweeps through the client: submit, wait, table, add points, retry, the jamming fit."""

import math

import pytest

import lfdem_client


def sweep_body(tiny_spec):
    return {"name": "py sweep", "base": tiny_spec(), "replicas": 1,
            "axes": {"control.stress": [1.0, 10.0], "configuration.generate.phi": [0.45, 0.5]}}


def test_a_sweep_end_to_end(client, tiny_spec):
    sweep = client.submit_sweep(sweep_body(tiny_spec))
    assert sweep.id.startswith("s-")
    assert sweep.wait(progress=False, timeout=240) is sweep
    assert [p["state"] for p in sweep.points] == ["completed"] * 4

    table = sweep.table(kind="lists")
    assert table["point"] == [0, 1, 2, 3]
    assert sorted(zip(table["configuration.generate.phi"], table["control.stress"])) == [
        (0.45, 1.0), (0.45, 10.0), (0.5, 1.0), (0.5, 10.0)]
    # Each row's numbers are its job's /result.
    for job_id, mean in zip(table["job_id"], table["eta_r_mean"]):
        assert mean == client.job(job_id).result()["quantities"]["eta_r"]["mean"]

    pd = pytest.importorskip("pandas")
    frame = sweep.table()
    assert isinstance(frame, pd.DataFrame) and len(frame) == 4
    assert frame["eta_r_mean"].tolist() == table["eta_r_mean"]

    # A third phi: the jamming fit needs three points or more.
    added = sweep.add_points(axes={"configuration.generate.phi": [0.40]})
    assert sorted(added) == [4, 5]
    sweep.wait(progress=False, timeout=240)
    assert len(sweep.table(kind="lists")["point"]) == 6

    # Nothing failed, so retry changes nothing; the reply says so.
    retried = sweep.retry()
    assert retried["action"] == "retry" and retried["changed"] == []
    assert len(retried["unchanged"]) == 6

    fit = sweep.jamming_fit(stress_min=1.0, stress_max=10.0)
    assert fit["sweep"]["id"] == sweep.id
    assert [g["phi"] for g in fit["sweep"]["groups"]] == [0.40, 0.45, 0.5]
    assert fit["phi_j"] > 0.5
    law = [(1 - g["phi"] / fit["phi_j"]) ** -2 for g in fit["sweep"]["groups"]]
    assert all(math.isfinite(x) for x in law)

    assert sweep.id in [s.id for s in client.sweeps()]


def test_a_bad_axis_names_it(client, tiny_spec):
    body = sweep_body(tiny_spec)
    body["axes"]["control.stress"] = [1.0, -5.0]
    with pytest.raises(lfdem_client.ApiError) as e:
        client.submit_sweep(body)
    assert e.value.status == 400 and e.value.field == "control.stress"


def test_jamming_fit_of_points(client):
    # Points on the law with phi_J = 0.6 exactly: the fit finds it.
    pts = [[phi, (1 - phi / 0.6) ** -2] for phi in (0.45, 0.5, 0.55)]
    fit = client.jamming_fit(points=pts)
    assert math.isclose(fit["phi_j"], 0.6, rel_tol=1e-6)
    with pytest.raises(lfdem_client.ApiError) as e:
        client.jamming_fit(points=[[0.5, 10.0], [0.55, 0.5]])
    assert e.value.status == 400 and e.value.field == "points[1][1]"


def test_relaxation_fit_of_points(client):
    # Points on A exp(-B strain) + C with Fig. 8's A, B, C: the fit gives them back.
    pts = [[g, 12 * math.exp(-0.15 * g) + 13] for g in [0.5 * k for k in range(40)]]
    fit = client.relaxation_fit(points=pts)
    assert math.isclose(fit["B"], 0.15, rel_tol=1e-6)
    assert math.isclose(fit["A"], 12, rel_tol=1e-6) and math.isclose(fit["C"], 13, rel_tol=1e-6)
    with pytest.raises(ValueError):
        client.relaxation_fit()


def test_wyart_cates_of_points(client):
    # Points on the Wyart-Cates law: the four parameters come back.
    law = {"phi_j0": 0.64, "phi_jmu": 0.58, "sigma_star": 1.0, "beta": 1.0}
    pts = []
    for sigma in (0.1, 0.3, 1, 3, 10, 30):
        f = math.exp(-((law["sigma_star"] / sigma) ** law["beta"]))
        phi_j = f * law["phi_jmu"] + (1 - f) * law["phi_j0"]
        for phi in (0.50, 0.53, 0.55):
            pts.append([phi, sigma, (1 - phi / phi_j) ** -2])
    fit = client.wyart_cates(points=pts)
    for key, value in law.items():
        assert math.isclose(fit[key], value, rel_tol=1e-4), key
