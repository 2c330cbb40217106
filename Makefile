# The few commands a person types. Each creates .venv on first use.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
HOST ?= 127.0.0.1
PORT ?= 8000
# The app writes its own JSON access lines; on SIGTERM, requests in flight get 30 s to finish.
# h11 (not httptools, which bounds no header) stops reading a request head at 64 KiB, and
# app.api.connections closes a connection whose head is not complete within 5 s, one that reads none of its answer for RESPONSE_WRITE_TIMEOUT_S, and the oldest idle one past MAX_CONNECTIONS.
UVICORN_OPTIONS := --no-access-log --timeout-graceful-shutdown 30 \
	--http app.api.connections:BoundedH11Protocol --h11-max-incomplete-event-size 65536 \
	--timeout-keep-alive 5

.PHONY: help serve test test-fast fuzz bench load openapi lint format

help: ## list the targets
	@grep -E '^[a-z][a-z-]*:.*## ' $(MAKEFILE_LIST) | sed 's/:.*## /\t/' | expand -t 14

$(BIN)/python:
	$(PYTHON) -m venv $(VENV) || python3 -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip

.stamp-runtime: pyproject.toml | $(BIN)/python
	$(BIN)/pip install --quiet -e '.[service,jsbsim]'
	touch $@

.stamp-test: pyproject.toml | $(BIN)/python
	$(BIN)/pip install --quiet -e '.[service,jsbsim,test,bench]'
	touch $@ .stamp-runtime

serve: .stamp-runtime ## install and run the service on http://127.0.0.1:8000
	$(BIN)/uvicorn app.main:app --host $(HOST) --port $(PORT) $(UVICORN_OPTIONS)

test: .stamp-test ## install the test extras and run the whole suite
	$(BIN)/pytest

UNIT_TESTS := tests/physics tests/identification tests/properties tests/test_examples.py \
	tests/test_layering.py

test-fast: .stamp-test ## the unit tests of the core, not the slow ones (about 2 min)
	$(BIN)/pytest -m "not slow" $(UNIT_TESTS)

fuzz: .stamp-test ## fuzz every operation of openapi/openapi.json (FUZZ_EXAMPLES per operation, 25)
	$(BIN)/pytest tests/fuzz/fuzz_openapi.py tests/fuzz/fuzz_hostile.py -p no:logging

bench: .stamp-test ## run the benchmarks and write BENCHMARKS.md
	$(BIN)/python -m bench

load: .stamp-test ## load test: a request mix against a multi-worker server; its BENCHMARKS.md section
	$(BIN)/python -m load

openapi: .stamp-runtime ## export openapi/openapi.json from the app
	$(BIN)/python -m app.openapi_export openapi/openapi.json

lint: .stamp-test ## ruff (lint and format check) on the code, mypy on app/
	$(BIN)/ruff check app tests bench load harness reports
	$(BIN)/ruff format --check app tests bench load harness reports
	$(BIN)/mypy app

format: .stamp-test ## rewrite the code as ruff formats it, and apply ruff's safe fixes
	$(BIN)/ruff check --fix app tests bench load harness reports
	$(BIN)/ruff format app tests bench load harness reports

.PHONY: image
image: ## build the container image offline (Debian base, wheelhouse, podman; as root) and check it
	bash ops/image/build.sh
	bash ops/image/check.sh
