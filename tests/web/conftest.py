"""A real service (:func:`harness.server.loopback_server`, with its own SQLite file) and a
headless Chromium driven by Playwright, for the dashboard's browser tests."""

from collections.abc import Iterator
from pathlib import Path

import pytest

from harness.server import loopback_server

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = ROOT / "tests" / "artifacts"


@pytest.fixture(scope="session")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """Base URL of a service started for these tests, on a fresh SQLite database."""
    database = tmp_path_factory.mktemp("web") / "studies.sqlite"
    with loopback_server(environment={"DATABASE_URL": f"sqlite:///{database}"}) as running:
        yield running.url


@pytest.fixture(scope="session")
def browser() -> Iterator[object]:
    """Headless Chromium from the system package (never a downloaded browser build)."""
    if not CHROMIUM.exists():
        pytest.skip(f"{CHROMIUM} is absent: install Debian's chromium to run the browser tests")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        yield browser
        browser.close()


def is_script_error(message) -> bool:
    """A console error other than the browser's note of an HTTP error status."""
    return message.type == "error" and not message.text.startswith("Failed to load resource")


@pytest.fixture
def page(browser, server: str) -> Iterator[object]:
    """A fresh page on the dashboard, 1600 x 1000 CSS pixels; script errors fail the test (a
    refused request's console line does not: the page reports those itself)."""
    context = browser.new_context(viewport={"width": 1600, "height": 1000}, base_url=server)
    page = context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda err: errors.append(str(err)))
    page.on("console", lambda msg: errors.append(msg.text) if is_script_error(msg) else None)
    page.goto("/")
    yield page
    context.close()
    assert not errors, f"the page logged errors: {errors}"


@pytest.fixture
def screenshot(page):
    """Save the whole page as tests/artifacts/<name>.png (ignored by git), scrolled to the top
    so the sticky title bar is drawn where it belongs."""

    def save(name: str) -> None:
        ARTIFACTS.mkdir(exist_ok=True)
        page.evaluate("window.scrollTo(0, 0)")
        page.screenshot(path=ARTIFACTS / f"{name}.png", full_page=True)

    return save
