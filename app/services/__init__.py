"""The service layer: what each endpoint does, between the schemas (the HTTP contract) and the
compute core.

A service takes a validated request model, calls :mod:`app.identification` and
:mod:`app.physics`, and returns the answer as plain data in the shape of the response model;
the studies' services also turn requests into what :mod:`app.store` keeps and the store's rows
into answers. Routes call one service each; schemas import no service and no store.
"""
