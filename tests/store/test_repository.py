"""The store's operations on both backends: round trips, numbering, concurrency, errors."""

import json
import math
import threading
from datetime import UTC, datetime

import pytest
from sqlalchemy import func, select
from sqlalchemy.exc import IntegrityError, StatementError
from sqlalchemy.orm import Session

from app.store import (
    IterationContent,
    IterationNotFoundError,
    StudyContent,
    StudyNotFoundError,
    open_store,
)
from app.store.tables import Iteration, Study

MEASUREMENT = {"kind": "frequency_response", "omega_rad_s": [1.0, 2.0, 4.0]}
RESOLVED = {"omega_rad_s": [1.0, 2.0, 4.0], "channels": {"r": {"real": [0.1, 1 / 3, -2e-17]}}}
MODEL = {"aircraft": {"preset": "navion"}, "effects": []}


def step(j: float, **change) -> IterationContent:
    return IterationContent(
        change={"label": f"J={j}", **change},
        model=MODEL,
        parameters={"Cn_r": -0.09, "unsteady_sidewash.F": 0.318},
        costs={"J": j, "channels": {"r": j}, "reduced_chi_square": j / 10},
        failing_bands=[{"channel": "r", "start_rad_s": 3.2, "stop_rad_s": 7.5}],
        fit=None if j > 100 else {"status": "converged", "estimates": {"Cn_r": {"std": 1e-3}}},
    )


@pytest.fixture
def store(database_url):
    store = open_store(database_url)
    yield store
    store.engine.dispose()


def new_study(store, name="flight 12", truth=None):
    content = StudyContent(MEASUREMENT, RESOLVED, MODEL, name=name, truth=truth)
    return store.create_study(content, [step(412.0)])


def test_study_reads_back_whole(store):
    created = new_study(store, truth={"model": MODEL})
    study = store.get_study(created.id)
    assert (study.name, study.measurement, study.measurement_data) == (
        "flight 12",
        MEASUREMENT,
        RESOLVED,
    )
    assert (study.starting_model, study.truth, study.owner, study.revealed_at) == (
        MODEL,
        {"model": MODEL},
        None,
        None,
    )
    assert study.created_at.tzinfo is not None
    assert abs(study.created_at - datetime.now(UTC)).total_seconds() < 60
    [first] = study.iterations
    assert (first.number, first.parent, first.fit) == (0, None, None)
    assert first.costs == step(412.0).costs and first.failing_bands == step(412.0).failing_bands


def test_iterations_are_numbered_in_order_and_keep_their_parent(store):
    study = new_study(store)
    second = store.add_iteration(study.id, step(90.0, add_effects=["unsteady_sidewash"]))
    third = store.add_iteration(study.id, step(38.0))
    assert (second.number, third.number) == (1, 2)
    assert store.get_study(study.id).iterations[-1].number == 2
    history = store.history(study.id)
    assert [(i.number, i.costs["J"]) for i in history] == [(0, 412.0), (1, 90.0), (2, 38.0)]
    assert history[1].change["add_effects"] == ["unsteady_sidewash"]


def test_the_store_refuses_two_iterations_with_one_number(store):
    study = new_study(store)
    with Session(store.engine) as session, pytest.raises(IntegrityError):
        session.add(Iteration(study_id=study.id, number=0, **vars(step(1.0))))
        session.commit()


def test_concurrent_iterations_all_land_on_consecutive_numbers(store):
    study = new_study(store)
    writers = 8
    start = threading.Barrier(writers)
    numbers: list[int] = []
    errors: list[BaseException] = []

    def write(j: float) -> None:
        start.wait()
        try:
            numbers.append(store.add_iteration(study.id, step(j)).number)
        except BaseException as err:  # noqa: BLE001 - reported by the assertion below
            errors.append(err)

    threads = [threading.Thread(target=write, args=(float(k),)) for k in range(writers)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert errors == []
    assert sorted(numbers) == list(range(1, writers + 1))
    stored = store.get_study(study.id).iterations
    assert [i.number for i in stored] == list(range(writers + 1))
    assert sorted(i.costs["J"] for i in stored[1:]) == [float(k) for k in range(writers)]


def test_unknown_study_is_reported_by_every_operation(store):
    missing = "0" * 32
    for operation in (
        lambda: store.get_study(missing),
        lambda: store.history(missing),
        lambda: store.add_iteration(missing, step(1.0)),
        lambda: store.set_diagnosis(missing, 0, {}),
        lambda: store.reveal(missing),
        lambda: store.delete_study(missing),
        lambda: store.stored_size(missing),
    ):
        with pytest.raises(StudyNotFoundError, match=missing):
            operation()


def test_the_stored_size_is_the_length_of_the_measurements_json_without_reading_them(store):
    """What decides whether a worker renders the study: about the JSON of the measurement and
    of the verification records (each backend writes its own spacing), another owner's None."""
    records = [{"t": [0.0, 0.01], "delta_a": [0.0, 0.1]}] * 50
    content = StudyContent(MEASUREMENT, RESOLVED, MODEL, verification=records)
    bare = new_study(store)
    verified = store.create_study(content, [step(1.0)])

    size = store.stored_size(bare.id)
    with_records = store.stored_size(verified.id)

    compact = len(json.dumps(MEASUREMENT, separators=(",", ":")))
    assert compact <= size <= len(json.dumps(MEASUREMENT)) + 4
    assert with_records - size >= len(json.dumps(records, separators=(",", ":")))
    with pytest.raises(StudyNotFoundError):
        store.owned_by("someone else").stored_size(bare.id)


@pytest.mark.parametrize("odd", ["\x00", "a\x00b", "x" * 32, "0" * 33, ""])
def test_what_cannot_be_an_id_is_not_found_on_every_backend(store, odd):
    """PostgreSQL refuses a NUL byte in a text parameter; it must never see one."""
    with pytest.raises(StudyNotFoundError):
        store.get_study(odd)


def test_diagnosis_is_stored_on_the_iteration_it_was_made_for(store):
    study = new_study(store)
    store.add_iteration(study.id, step(90.0))
    store.set_diagnosis(study.id, 0, {"verdict": {"missing_effect": "unsteady_sidewash"}})
    first, second = store.get_study(study.id).iterations
    assert first.diagnosis == {"verdict": {"missing_effect": "unsteady_sidewash"}}
    assert second.diagnosis is None
    with pytest.raises(IterationNotFoundError, match="no iteration 5"):
        store.set_diagnosis(study.id, 5, {})


def test_delete_removes_the_study_and_its_iterations(store):
    kept, deleted = new_study(store), new_study(store)
    store.add_iteration(deleted.id, step(1.0))
    store.delete_study(deleted.id)
    with pytest.raises(StudyNotFoundError):
        store.get_study(deleted.id)
    with Session(store.engine) as session:
        rows = session.execute(
            select(Iteration.study_id, func.count()).group_by(Iteration.study_id)
        ).all()
    assert rows == [(kept.id, 1)]


def test_list_is_newest_first_with_counts_and_latest_costs(store):
    older = new_study(store, name="older")
    newer = new_study(store, name="newer", truth={"model": MODEL})
    store.add_iteration(older.id, step(38.0))
    summaries = store.list_studies(limit=10)
    assert [s.study.id for s in summaries] == [newer.id, older.id]
    assert [(s.challenge, s.iteration_count, s.latest.number) for s in summaries] == [
        (True, 1, 0),
        (False, 2, 1),
    ]
    assert summaries[1].latest.costs["J"] == 38.0
    assert [s.study.id for s in store.list_studies(limit=1, offset=1)] == [older.id]


def test_reveal_records_the_first_time_only(store):
    study = new_study(store, truth={"model": MODEL})
    first = store.reveal(study.id).revealed_at
    assert first is not None
    assert store.reveal(study.id).revealed_at == first
    assert store.reveal(new_study(store).id).revealed_at is None


def test_a_failed_write_stores_nothing(store):
    bad = IterationContent(**{**vars(step(1.0)), "costs": {"J": math.nan}})
    content = StudyContent(MEASUREMENT, RESOLVED, MODEL)
    with pytest.raises((StatementError, ValueError), match="Out of range float values"):
        store.create_study(content, [step(412.0), bad])
    with Session(store.engine) as session:
        assert session.scalar(select(func.count()).select_from(Study)) == 0
        assert session.scalar(select(func.count()).select_from(Iteration)) == 0
