"""The dashboard against a service that requires API keys: without a key the studies are
refused (401, shown on the page); with the key typed in, they load."""

from collections.abc import Iterator

import pytest

from harness.server import loopback_server

pytestmark = pytest.mark.slow

KEY = "dashboard-test-key"


@pytest.fixture(scope="module")
def keyed_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    database = tmp_path_factory.mktemp("keyed") / "studies.sqlite"
    environment = {"DATABASE_URL": f"sqlite:///{database}", "API_KEYS": KEY}
    with loopback_server(environment=environment) as running:
        yield running.url


def test_the_page_sends_the_api_key_it_is_given(browser, keyed_server):
    context = browser.new_context(base_url=keyed_server)
    page = context.new_page()
    with page.expect_response(lambda r: "/v1/studies" in r.url) as refused:
        page.goto("/")
    assert refused.value.status == 401

    page.fill("#api-key", KEY)
    with page.expect_response(lambda r: "/v1/studies" in r.url) as listed:
        page.dispatch_event("#api-key", "change")
    assert listed.value.status == 200
    assert listed.value.request.headers["x-api-key"] == KEY
    context.close()
