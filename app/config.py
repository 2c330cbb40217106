"""The service's settings: one pydantic-settings object, read from the environment."""

from functools import lru_cache

from pydantic import Field, FilePath, SecretStr
from pydantic_settings import BaseSettings


class Settings(BaseSettings):
    """Limits and options of the HTTP service; each field may be set by an environment variable
    of the same name (case-insensitive), e.g. ``MAX_FREQUENCY_POINTS=5000``."""

    max_frequency_points: int = Field(
        20_000, gt=0, description="Most frequencies one request may ask for (points per grid)."
    )
    max_body_bytes: int = Field(
        16 * 1024 * 1024, gt=0, description="Largest accepted request body, bytes."
    )
    max_header_bytes: int = Field(
        32 * 1024,
        gt=0,
        description="Largest accepted request head (every header's name and value), bytes; "
        "above it the request is a 431. The servers started by make and the image also stop "
        "reading a head at this size (uvicorn --h11-max-incomplete-event-size).",
    )
    body_read_timeout_s: float = Field(
        30.0,
        gt=0,
        description="Longest a request body may take to arrive, s, from the first read; a "
        "client that stalls past it gets a 408 and its connection is closed.",
    )
    response_write_timeout_s: float = Field(
        30.0,
        gt=0,
        description="Longest a client may read none of an answer whose unread part is over the "
        "connection's buffer mark (64 KiB), s; past it the connection is aborted and the "
        "answer's memory freed. The servers started by make and the image apply it "
        "(app.api.connections); as long as body_read_timeout_s, the time a client has "
        "to send.",
    )
    max_connections: int | None = Field(
        None,
        gt=0,
        description="Most open client connections of one server process; past it each new "
        "connection closes the longest idle one (app.api.connections, in the servers started "
        "by make and the image), so that the descriptors never run out and probes are "
        "answered. Default: the descriptor limit (RLIMIT_NOFILE) less 256.",
    )
    offload_body_bytes: int = Field(
        64 * 1024,
        gt=0,
        description="Request bodies of at least this many bytes are decoded, validated (time "
        "histories estimated) and answered by a worker process, at most max_concurrent_heavy "
        "at once, so that they do not hold up the server's process (the probes, small "
        "requests).",
    )
    offload_answer_points: int = Field(
        50_000,
        gt=0,
        description="Frequency-response answers of at least this many points (frequencies x "
        "models x pairs; about 4 MB of JSON) are built by a worker process, like large "
        "bodies: building and rendering one holds an interpreter some 13 ms (50 ms for the "
        "16 MB of max_answer_points), which in the server's process would delay the probes. "
        "The default request (500 frequencies x 2 models x 10 pairs) is answered in process.",
    )
    max_synthesis_samples: int = Field(
        100_000,
        gt=0,
        description="Most time samples (over all records) one synthesis may produce, and one "
        "simulation or verification may take; the default keeps the answer, POSTed back as a "
        "measurement, under max_body_bytes.",
    )
    max_time_samples: int = Field(
        2_000_000,
        gt=0,
        description="Most time samples (per signal, over all records) one measured time history "
        "may hold; uploads are also bounded by max_body_bytes.",
    )
    max_records: int = Field(
        100, gt=0, description="Most records (manoeuvres) one measured time history may hold."
    )
    max_compute_points: int = Field(
        100_000,
        gt=0,
        description="Compute budget of one frequency-response request: frequencies x models "
        "(each model evaluated at each frequency); above it the request is a 422.",
    )
    max_answer_points: int = Field(
        200_000,
        gt=0,
        description="Largest frequency-response answer: frequencies x models x input/output "
        "pairs (each point 4 numbers, about 78 bytes of JSON); above it the request is a 422. "
        "The default answers every pair of one model on the largest grid "
        "(max_frequency_points), about 16 MB: no larger than the largest body accepted.",
    )
    max_identification_work: int = Field(
        200_000,
        gt=0,
        description="Compute budget of one fit or diagnosis: measured frequencies x free "
        "parameters x candidate effects (1 for a fit); above it the request is a 422.",
    )
    fit_time_limit_s: float = Field(
        10.0,
        gt=0,
        description="Wall-clock limit of one fit, s; a fit stopped by it returns its best point "
        "with status 'time_limit'.",
    )
    diagnosis_time_limit_s: float = Field(
        30.0,
        gt=0,
        description="Wall-clock limit of one diagnosis, s; candidates not reached are listed as "
        "untried, with status 'time_limit'.",
    )
    max_concurrent_heavy: int = Field(
        2,
        gt=0,
        description="Most fits, diagnoses and large request bodies one server process handles "
        "at once; the others wait. Large bodies are handled by as many worker processes.",
    )
    worker_time_limit_s: float = Field(
        60.0,
        gt=0,
        description="Longest a worker process may take over one large request body (decoding, "
        "validation, estimation and the computation), s; past it the worker is replaced and "
        "the request is a 503. Above diagnosis_time_limit_s, at which diagnoses stop by "
        "themselves, so that it stops only the work no other limit bounds.",
    )
    heavy_queue_wait_s: float = Field(
        5.0,
        ge=0,
        description="Longest wait for a free slot of max_concurrent_heavy, s; after it the "
        "request is a 503 with Retry-After.",
    )
    max_heavy_waiting: int = Field(
        8,
        ge=0,
        description="Most fits and diagnoses that wait for a slot at once; more are a 503 at "
        "once (each waiter holds one of the threads that every other request needs too).",
    )
    request_threads: int = Field(
        40,
        gt=0,
        description="Threads that run the synchronous routes (fits, studies ...) of one server "
        "process; anyio's default, 40.",
    )
    liveness_stall_s: float = Field(
        120.0,
        gt=0,
        description="/livez is a 503 (wedged) once every request thread has been held by the "
        "same requests this long, s, while others wait for one. Above every limit that "
        "releases a thread (worker_time_limit_s, diagnosis_time_limit_s, the store's), so that "
        "only a process that no longer progresses is restarted.",
    )
    access_log: bool = Field(
        True,
        description="Write one JSON line per request (request id, method, route, status, "
        "duration) to stderr.",
    )
    database_url: str = Field(
        "sqlite:///./data/studies.db",
        description=(
            "SQLAlchemy URL of the study store: sqlite:///<path> (the default; file and folder "
            "created on start) or postgresql+psycopg://<user>:<password>@<host>/<database>."
        ),
    )
    store_connect_timeout_s: float = Field(
        3.0,
        ge=2,
        description="Longest wait to connect to PostgreSQL, s (whole seconds); a down store "
        "is then a 503 within it.",
    )
    store_statement_timeout_s: float = Field(
        10.0,
        gt=0,
        description="Longest one statement (or a wait for a lock) may run on PostgreSQL, s; "
        "a statement, commit or rollback that has not returned 2 s after it (the server "
        "cannot answer at all) has its connection shut down, and the request is a 503.",
    )
    store_pool_timeout_s: float = Field(
        5.0,
        gt=0,
        description="Longest a study request waits for a free connection to the store, s; "
        "a hung store holds at most the pool's connections (5), the other requests get a 503.",
    )
    cors_origins: list[str] = Field(
        default_factory=list,
        description="Origins allowed to call the API from a browser (CORS), as a JSON list "
        '(CORS_ORIGINS=["https://dash.example.com"]); empty: none.',
    )
    api_keys: SecretStr = Field(
        SecretStr(""),
        description="API keys, comma-separated. When any key is configured (here or in "
        "api_keys_file), every /v1/studies endpoint requires one, and each key sees only the "
        "studies created with it; empty: access control off.",
    )
    api_keys_file: FilePath | None = Field(
        None,
        description="A file of API keys, one per line (blank lines and lines starting with # "
        "ignored), read once when the process first needs them; added to api_keys.",
    )
    require_key_for_compute: bool = Field(
        False,
        description="When API keys are configured, require one on the stateless compute "
        "endpoints too (everything under /v1 besides the studies); off by default.",
    )


@lru_cache
def get_settings() -> Settings:
    """The settings, read once from the environment."""
    return Settings()
