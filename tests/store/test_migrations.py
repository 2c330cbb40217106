"""The Alembic migrations build exactly the schema the ORM declares, on both backends."""

from datetime import UTC, datetime

import pytest
from alembic import command
from alembic.autogenerate import compare_metadata
from alembic.config import Config
from alembic.migration import MigrationContext
from sqlalchemy import MetaData, inspect, select, text

from app.store import create_store_engine, migrate
from app.store.database import MIGRATIONS
from app.store.tables import Base


def test_migration_creates_the_schema_the_tables_declare(database_url):
    engine = create_store_engine(database_url)
    migrate(engine)
    with engine.connect() as connection:
        differences = compare_metadata(MigrationContext.configure(connection), Base.metadata)
    engine.dispose()
    assert differences == []


def test_migrating_twice_is_a_no_op_and_downgrade_drops_the_tables(database_url):
    engine = create_store_engine(database_url)
    migrate(engine)
    migrate(engine)
    with engine.connect() as connection:
        assert connection.scalar(text("SELECT version_num FROM alembic_version")) == "0003"
    assert {"studies", "iterations"} <= set(inspect(engine).get_table_names())
    config = Config()
    config.set_main_option("script_location", str(MIGRATIONS))
    with engine.begin() as connection:
        config.attributes["connection"] = connection
        command.downgrade(config, "base")
    assert set(inspect(engine).get_table_names()) == {"alembic_version"}
    engine.dispose()


def _config(connection) -> Config:
    config = Config()
    config.set_main_option("script_location", str(MIGRATIONS))
    config.attributes["connection"] = connection
    return config


@pytest.mark.parametrize(
    ("revision", "before", "column"),
    [("0002", "0001", "provenance"), ("0003", "0002", "verification")],
)
def test_a_migration_keeps_the_studies_with_its_new_column_empty_and_so_does_its_downgrade(
    database_url, revision, before, column
):
    """Studies stored at ``before`` survive the upgrade with ``column`` NULL, and the downgrade
    drops the column without copying the table (the iterations' cascade deletes nothing)."""
    engine = create_store_engine(database_url)
    migrate(engine, before)
    tables = MetaData()
    tables.reflect(engine)
    studies, iterations = tables.tables["studies"], tables.tables["iterations"]
    now = datetime(2026, 12, 16, 10, 0, 0, tzinfo=UTC)
    study = revision[-1] * 32
    with engine.begin() as connection:
        connection.execute(studies.insert().values(
            id=study, created_at=now, measurement={}, measurement_data={}, starting_model={}
        ))  # fmt: skip
        connection.execute(iterations.insert().values(
            study_id=study, number=0, created_at=now, change={}, model={}, parameters={},
            costs={}, failing_bands=[],
        ))  # fmt: skip
    migrate(engine, revision)
    with engine.connect() as connection:
        assert connection.execute(text(f"SELECT id, {column} FROM studies")).all() == [
            (study, None)
        ]
    with engine.begin() as connection:
        command.downgrade(_config(connection), before)
    assert column not in {c["name"] for c in inspect(engine).get_columns("studies")}
    with engine.connect() as connection:
        assert connection.execute(select(iterations.c.number)).scalars().all() == [0]
    engine.dispose()


def test_sqlite_runs_in_wal_mode_with_foreign_keys_in_a_created_folder(tmp_path):
    engine = create_store_engine(f"sqlite:///{tmp_path}/new/folder/studies.db")
    with engine.connect() as connection:
        assert connection.exec_driver_sql("PRAGMA journal_mode").scalar() == "wal"
        assert connection.exec_driver_sql("PRAGMA foreign_keys").scalar() == 1
        assert connection.exec_driver_sql("PRAGMA synchronous").scalar() == 2  # FULL
    engine.dispose()
    assert (tmp_path / "new" / "folder" / "studies.db").is_file()
