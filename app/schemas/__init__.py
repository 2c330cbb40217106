"""The HTTP contract (pydantic v2): request and response bodies, and their conversion to and
from the compute core."""
