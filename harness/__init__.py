"""What the benchmarks (:mod:`bench`), the load tests (:mod:`load`) and the tests share: the
service started as a real process on loopback (:mod:`harness.server`), a proxy that stalls a
connection (:mod:`harness.proxy`), timing statistics (:mod:`harness.timing`) and the tables of
``BENCHMARKS.md`` (:mod:`harness.report`). It imports neither of its users."""
