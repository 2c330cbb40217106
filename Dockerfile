# The service: the same package and the same server as `make serve`.
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

WORKDIR /srv
COPY pyproject.toml README.md ./
COPY app ./app
# /srv/data holds the default SQLite store; created here so that a volume mounted on it
# starts out writable by the service user.
RUN pip install ".[jsbsim]" && useradd --create-home --uid 1000 service \
    && mkdir /srv/data && chown service /srv /srv/data
VOLUME /srv/data

USER service
EXPOSE 8000
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
    CMD ["python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/health', timeout=4)"]
# JSON access lines come from the app. On SIGTERM uvicorn gives requests in flight up to 30 s;
# docker stop waits 10 s before SIGKILL unless told otherwise: `docker stop -t 35`.
# h11 (not httptools, which bounds no header) stops reading a request head at 64 KiB.
CMD ["uvicorn", "app.main:app", "--host", "0.0.0.0", "--port", "8000", \
     "--no-access-log", "--timeout-graceful-shutdown", "30", \
     "--http", "h11", "--h11-max-incomplete-event-size", "65536"]
