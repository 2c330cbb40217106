# The service: the same package and the same server as `make serve`.
#
# Public build (base python:3.11-slim, dependencies from PyPI):
#   docker build -t lateral-dynamics .
# Offline build (no registry, no network; ops/image/build.sh does this): a base image made from
# Debian's packages and a wheelhouse downloaded on the host beforehand:
#   podman build --isolation chroot --build-arg BASE_IMAGE=localhost/bookworm-python:3.11 \
#       --build-arg OFFLINE=1 -t localhost/lateral-dynamics .
# Either base has python3.11 as `python3`; the service lives in a venv at /opt/venv (on PATH),
# so that a Debian python's pip (PEP 668) and the official image's are used the same way.
ARG BASE_IMAGE=python:3.11-slim

FROM ${BASE_IMAGE} AS build
LABEL org.opencontainers.image.title="lateral-dynamics"
# OFFLINE=1: install the project wheel and its dependencies from ops/image/wheelhouse only.
ARG OFFLINE=
ENV PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1
WORKDIR /src
COPY ops/image/wheelhouse/ /wheelhouse/
COPY pyproject.toml README.md ./
COPY app ./app
RUN python3 -m venv /opt/venv \
    && if [ -n "$OFFLINE" ]; then \
         /opt/venv/bin/pip install --no-index --find-links /wheelhouse "lateral-dynamics[service,jsbsim]"; \
       else \
         /opt/venv/bin/pip install ".[service,jsbsim]"; \
       fi

FROM ${BASE_IMAGE}
LABEL org.opencontainers.image.title="lateral-dynamics"
ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    VIRTUAL_ENV=/opt/venv \
    PATH=/opt/venv/bin:/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
COPY --from=build /opt/venv /opt/venv
WORKDIR /srv
# /srv/data holds the default SQLite store (DATABASE_URL sqlite:///./data/studies.db from /srv);
# created here so that a volume mounted on it starts out writable by the service user.
RUN useradd --create-home --uid 1000 service \
    && mkdir /srv/data && chown service /srv /srv/data
VOLUME /srv/data

USER service
EXPOSE 8000
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
    CMD ["python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/health', timeout=4)"]
# JSON access lines come from the app. On SIGTERM uvicorn gives requests in flight up to 30 s;
# docker stop waits 10 s before SIGKILL unless told otherwise: `docker stop -t 35`.
# h11 (not httptools, which bounds no header) stops reading a request head at 64 KiB, and
# app.api.connections closes a connection whose head is not complete within 5 s, one that reads none of its answer for RESPONSE_WRITE_TIMEOUT_S, and the oldest idle one past MAX_CONNECTIONS.
CMD ["uvicorn", "app.main:app", "--host", "0.0.0.0", "--port", "8000", \
     "--no-access-log", "--timeout-graceful-shutdown", "30", \
     "--http", "app.api.connections:BoundedH11Protocol", \
     "--h11-max-incomplete-event-size", "65536", "--timeout-keep-alive", "5"]
