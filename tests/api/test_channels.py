"""GET /v1/channels: the model's outputs and inputs, as the physics core names them."""

from app.physics.channels import INPUTS, OUTPUTS


def test_channels_lists_the_outputs_in_state_order_and_the_inputs(client):
    response = client.get("/v1/channels")
    assert response.status_code == 200
    body = response.json()
    assert [c["name"] for c in body["outputs"]] == list(OUTPUTS)
    assert [c["name"] for c in body["inputs"]] == list(INPUTS)
    units = {c["name"]: c["unit"] for c in body["outputs"] + body["inputs"]}
    assert units == {
        "beta": "rad", "p": "rad/s", "r": "rad/s", "phi": "rad", "ay": "ft/s^2 (m/s^2 in SI)",
        "delta_a": "rad", "delta_r": "rad",
    }  # fmt: skip


def test_the_frequency_response_answers_every_output(client):
    response = client.post("/v1/frequency-response", json={"frequency": {"omega": [1.0]}})
    assert response.status_code == 200
    for channels in response.json()["responses"].values():
        assert list(channels) == list(OUTPUTS)
