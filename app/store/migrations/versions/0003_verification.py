"""A study's verification records: time histories its fits never see.

A nullable JSON column: studies stored before it (and every study without records) hold null.
The per-iteration results live in the iterations' ``costs`` JSON, which needs no change.

Revision ID: 0003
Revises: 0002
Create Date: 2026-12-16
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0003"
down_revision: str | None = "0002"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.add_column("studies", sa.Column("verification", sa.JSON(), nullable=True))


def downgrade() -> None:
    # ALTER TABLE ... DROP COLUMN on both backends (SQLite >= 3.35), not a batch copy: on
    # SQLite that would drop the old table, and with it, by the foreign key's cascade, every
    # iteration.
    op.drop_column("studies", "verification")
