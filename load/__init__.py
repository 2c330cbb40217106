"""The load test (``make load``): a mix of requests against a multi-worker uvicorn on loopback."""
