"""The dashboard's files as the service serves them: the page, its modules, plotly.js."""

from pathlib import Path

import httpx
import plotly

from app.api.routes.web import WEB_DIR


def test_root_serves_the_dashboard_page(server):
    response = httpx.get(f"{server}/")
    assert response.status_code == 200
    assert response.headers["content-type"].startswith("text/html")
    assert 'id="bode-plot"' in response.text


def test_every_module_the_page_imports_is_served_as_javascript(server):
    for path in WEB_DIR.glob("*.js"):
        response = httpx.get(f"{server}/web/{path.name}")
        assert response.status_code == 200, path.name
        assert response.headers["content-type"].startswith("text/javascript")


def test_plotly_js_is_the_plotly_package_bundle(server):
    bundle = Path(plotly.__file__).parent / "package_data" / "plotly.min.js"
    response = httpx.get(f"{server}/web/plotly.min.js")
    assert response.status_code == 200
    assert response.content == bundle.read_bytes()


def test_files_outside_the_dashboard_are_not_served(server):
    for name in ("nope.js", "web.py", "..%2Fconfig.py", "%2E%2E"):
        assert httpx.get(f"{server}/web/{name}").status_code == 404, name


def test_page_fetches_nothing_from_outside_the_service():
    for path in WEB_DIR.iterdir():
        text = path.read_text()
        assert "http://" not in text and "https://" not in text, path.name


def test_dashboard_routes_are_not_in_the_openapi_schema(server):
    paths = httpx.get(f"{server}/openapi.json").json()["paths"]
    assert not [path for path in paths if path == "/" or path.startswith("/web")]


def test_the_csv_help_names_every_column_a_record_may_hold():
    """Issue 24: the upload's help left out delta_r and ay."""
    page = (Path(__file__).resolve().parents[2] / "app" / "web" / "index.html").read_text()
    help_text = page.split('id="csv-format"', 1)[1].split("</p>", 1)[0]
    for column in ("delta_a", "delta_r", "beta,p,r,phi,ay"):
        assert column in help_text, column
