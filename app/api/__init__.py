"""The HTTP layer: routers, one module per resource, and the mapping of domain errors."""
