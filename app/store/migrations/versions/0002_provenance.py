"""The provenance of a study's frequency response estimated from time histories.

A nullable JSON column: studies stored before it (and every study of a measured frequency
response) hold null.

Revision ID: 0002
Revises: 0001
Create Date: 2026-12-20
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0002"
down_revision: str | None = "0001"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.add_column("studies", sa.Column("provenance", sa.JSON(), nullable=True))


def downgrade() -> None:
    # ALTER TABLE ... DROP COLUMN on both backends (SQLite >= 3.35), not a batch copy: on
    # SQLite that would drop the old table, and with it, by the foreign key's cascade, every
    # iteration.
    op.drop_column("studies", "provenance")
