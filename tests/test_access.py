"""Access control through the ASGI app: API keys on the studies, one owner's studies hidden
from another, the hash of the key as owner, compute endpoints open unless configured, CORS.

Each test builds the app with its own settings and a fresh SQLite store in ``tmp_path``.
"""

import hashlib
import sqlite3
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from app.api import workers
from app.config import get_settings
from app.main import create_app
from app.schemas.measurement import EXAMPLE_FREQUENCY_RESPONSE

ALPHA, BETA = "alpha-5b1f0c3e9d2a4e67", "beta-0c7d9e4f1a2b3c58"
STUDY = {"measurement": EXAMPLE_FREQUENCY_RESPONSE, "model": {"aircraft": {"preset": "navion"}}}
UNKNOWN_ID = "0" * 32
FREQUENCY_RESPONSE = {"frequency": {"omega": [1.0, 5.0]}}

Service = Callable[..., TestClient]


@pytest.fixture
def service(monkeypatch, tmp_path) -> Iterator[Service]:
    """``service(NAME=value, ...)``: a client of an app with those settings and its own store."""

    def configured(**environment: object) -> TestClient:
        monkeypatch.setenv("DATABASE_URL", f"sqlite:///{tmp_path}/studies.db")
        for name, value in environment.items():
            monkeypatch.setenv(name, str(value))
        get_settings.cache_clear()
        return TestClient(create_app())

    yield configured
    get_settings.cache_clear()
    workers.stop_pool()


def bearer(key: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {key}"}


def create_study(client: TestClient, headers: dict[str, str]) -> str:
    response = client.post("/v1/studies", json=STUDY, headers=headers)
    assert response.status_code == 201, response.text
    return response.json()["id"]


def studies_operations() -> list[tuple[str, str]]:
    """(method, path) of every studies operation in the app's OpenAPI schema."""
    paths = create_app().openapi()["paths"]
    return sorted(
        (method.upper(), path.replace("{study_id}", UNKNOWN_ID))
        for path, operations in paths.items()
        if path.startswith("/v1/studies")
        for method in operations
    )


@pytest.mark.parametrize(("method", "path"), studies_operations())
def test_every_studies_endpoint_without_a_key_is_a_401_with_a_challenge(service, method, path):
    client = service(API_KEYS=f"{ALPHA},{BETA}")

    response = client.request(method, path)

    assert response.status_code == 401
    assert response.headers["www-authenticate"].startswith("Bearer")
    assert "API key is required" in response.json()["detail"]


@pytest.mark.parametrize("headers", [bearer("not-a-key"), {"X-API-Key": "not-a-key"}])
def test_a_wrong_key_is_a_401_naming_an_invalid_token(service, headers):
    client = service(API_KEYS=ALPHA)

    response = client.get("/v1/studies", headers=headers)

    assert response.status_code == 401
    assert 'error="invalid_token"' in response.headers["www-authenticate"]
    assert response.json()["detail"] == "the API key is not valid"


def test_a_key_is_taken_as_a_bearer_token_or_as_x_api_key(service):
    client = service(API_KEYS=f"{ALPHA},{BETA}")

    study_id = create_study(client, bearer(ALPHA))

    assert client.get(f"/v1/studies/{study_id}", headers={"X-API-Key": ALPHA}).status_code == 200


@pytest.mark.parametrize(
    ("method", "suffix"),
    [("GET", ""), ("GET", "/history"), ("GET", "/export"), ("POST", "/iterations"),
     ("POST", "/diagnose"), ("POST", "/reveal"), ("DELETE", "")],
)  # fmt: skip
def test_another_keys_study_is_a_404_like_a_study_that_does_not_exist(service, method, suffix):
    client = service(API_KEYS=f"{ALPHA},{BETA}")
    study_id = create_study(client, bearer(ALPHA))
    body = {} if method == "POST" else None

    theirs = client.request(
        method, f"/v1/studies/{study_id}{suffix}", json=body, headers=bearer(BETA)
    )
    missing = client.request(
        method, f"/v1/studies/{UNKNOWN_ID}{suffix}", json=body, headers=bearer(BETA)
    )

    assert theirs.status_code == missing.status_code == 404
    assert theirs.json()["detail"] == missing.json()["detail"].replace(UNKNOWN_ID, study_id)
    assert client.get(f"/v1/studies/{study_id}", headers=bearer(ALPHA)).status_code == 200


def test_each_key_lists_only_its_own_studies(service):
    client = service(API_KEYS=f"{ALPHA},{BETA}")
    alphas = {create_study(client, bearer(ALPHA)) for _ in range(2)}
    betas = {create_study(client, bearer(BETA))}

    listed = {
        key: {s["id"] for s in client.get("/v1/studies", headers=bearer(key)).json()["studies"]}
        for key in (ALPHA, BETA)
    }

    assert listed == {ALPHA: alphas, BETA: betas}


def test_an_imported_study_belongs_to_the_key_that_imports_it(service):
    client = service(API_KEYS=f"{ALPHA},{BETA}")
    document = client.get(
        f"/v1/studies/{create_study(client, bearer(ALPHA))}/export", headers=bearer(ALPHA)
    ).json()

    imported = client.post("/v1/studies/import", json=document, headers=bearer(BETA))

    assert imported.status_code == 201, imported.text
    new_id = imported.json()["id"]
    assert client.get(f"/v1/studies/{new_id}", headers=bearer(BETA)).status_code == 200
    assert client.get(f"/v1/studies/{new_id}", headers=bearer(ALPHA)).status_code == 404


def test_the_store_keeps_the_sha256_of_the_key_never_the_key(service, tmp_path):
    client = service(API_KEYS=ALPHA)
    study_id = create_study(client, bearer(ALPHA))

    with sqlite3.connect(tmp_path / "studies.db") as connection:
        [(owner,)] = connection.execute("SELECT owner FROM studies WHERE id = ?", (study_id,))
    assert owner == hashlib.sha256(ALPHA.encode()).hexdigest()
    for path in tmp_path.glob("studies.db*"):  # the database and its write-ahead log
        assert ALPHA.encode() not in path.read_bytes(), path


def test_without_configured_keys_the_studies_are_open(service):
    client = service()

    study_id = create_study(client, {})

    assert client.get(f"/v1/studies/{study_id}").status_code == 200


def test_compute_endpoints_stay_open_while_keys_guard_the_studies(service):
    client = service(API_KEYS=ALPHA)

    assert client.post("/v1/frequency-response", json=FREQUENCY_RESPONSE).status_code == 200
    assert client.get("/v1/effects").status_code == 200
    assert client.get("/v1/studies").status_code == 401


def test_require_key_for_compute_closes_the_compute_endpoints_only(service):
    client = service(API_KEYS=ALPHA, REQUIRE_KEY_FOR_COMPUTE="true")

    refused = client.post("/v1/frequency-response", json=FREQUENCY_RESPONSE)
    served = client.post("/v1/frequency-response", json=FREQUENCY_RESPONSE, headers=bearer(ALPHA))

    assert refused.status_code == 401 and "www-authenticate" in refused.headers
    assert served.status_code == 200
    assert client.get("/v1/presets").status_code == 401
    for probe in ("/health", "/livez", "/metrics"):
        assert client.get(probe).status_code == 200, probe
    readiness = client.get("/readyz")  # a 503 while the workers start: not a 401
    assert readiness.status_code in (200, 503) and "checks" in readiness.json()


def test_keys_are_read_from_a_file_without_its_comments(service, tmp_path: Path):
    keys = tmp_path / "keys.txt"
    keys.write_text(f"# the dashboard's key\n{BETA}\n\n")
    client = service(API_KEYS_FILE=keys)

    assert client.get("/v1/studies", headers=bearer(BETA)).status_code == 200
    assert client.get("/v1/studies", headers=bearer("# the dashboard's key")).status_code == 401
    assert client.get("/v1/studies").status_code == 401


def test_a_keys_file_without_keys_stops_the_start(service, tmp_path: Path):
    keys = tmp_path / "keys.txt"
    keys.write_text("# no key yet\n\n")
    with pytest.raises(RuntimeError, match="holds no key"):
        service(API_KEYS_FILE=keys)


def test_a_configured_cors_origin_may_send_keys_and_json(service):
    client = service(API_KEYS=ALPHA, CORS_ORIGINS='["https://dash.example.com"]')
    preflight = {
        "Access-Control-Request-Method": "POST",
        "Access-Control-Request-Headers": "authorization, content-type, x-api-key",
    }

    allowed = client.options(
        "/v1/studies", headers={"Origin": "https://dash.example.com", **preflight}
    )
    other = client.options("/v1/studies", headers={"Origin": "https://evil.example", **preflight})

    assert allowed.status_code == 200
    assert allowed.headers["access-control-allow-origin"] == "https://dash.example.com"
    assert "access-control-allow-origin" not in other.headers
