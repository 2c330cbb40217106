"""The study store's tables (SQLAlchemy 2 ORM): one row per study, one per iteration.

Everything a study holds beyond its identity is JSON, written by ``app.schemas.study``: the
measurement as the user sent it, as resolved to a frequency response, and how that was
estimated (when from time histories), the models, the fit results and costs. The tables know
nothing of their meaning; the one rule they enforce is that iteration numbers are unique within
a study (``uq_iterations_study_number``), which is what makes concurrent iterations land on
consecutive numbers.
"""

from datetime import UTC, datetime
from typing import Any

from sqlalchemy import JSON, DateTime, ForeignKey, Integer, String, TypeDecorator, UniqueConstraint
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, relationship

ID_LENGTH = 32
"""Characters of a study id: a UUID4 in hex."""


class UTCDateTime(TypeDecorator[datetime]):
    """A timezone-aware UTC timestamp on every backend (SQLite keeps no offset: add it back)."""

    impl = DateTime(timezone=True)
    cache_ok = True

    def process_bind_param(self, value: datetime | None, dialect: Any) -> datetime | None:
        return None if value is None else value.astimezone(UTC)

    def process_result_value(self, value: datetime | None, dialect: Any) -> datetime | None:
        if value is None or value.tzinfo is not None:
            return value
        return value.replace(tzinfo=UTC)


class Base(DeclarativeBase):
    """Declarative base of the store's tables."""

    type_annotation_map = {
        dict[str, Any]: JSON(none_as_null=True),
        list[Any]: JSON(none_as_null=True),
        datetime: UTCDateTime(),
    }


def utc_now() -> datetime:
    """The current time, timezone-aware UTC."""
    return datetime.now(UTC)


class Study(Base):
    """A measurement, a starting model and the ordered iterations of improving that model.

    Attributes
    ----------
    measurement : the measurement exactly as ingested (the request's JSON)
    measurement_data : the same measurement resolved to a frequency response (what fits use)
    provenance : how ``measurement_data`` was estimated from time histories (which records
        made which channel, windows, period...); None when a frequency response was sent, or
        for a study stored before revision 0002 kept it
    starting_model : the model the study began with (the request's JSON)
    truth : for a challenge, the hidden truth model and the synthesis recipe; None otherwise
    revealed_at : when a challenge's truth was revealed; None while it is hidden
    verification : the verification records (time histories the fits never see, as sent),
        or None (none, or a study stored before revision 0003)
    owner : the API key owner who created the study; None while access control is off
    """

    __tablename__ = "studies"

    id: Mapped[str] = mapped_column(String(ID_LENGTH), primary_key=True)
    name: Mapped[str | None] = mapped_column(String(200))
    owner: Mapped[str | None] = mapped_column(String(200), index=True)
    created_at: Mapped[datetime] = mapped_column(default=utc_now, index=True)
    measurement: Mapped[dict[str, Any]]
    measurement_data: Mapped[dict[str, Any]]
    provenance: Mapped[dict[str, Any] | None]
    starting_model: Mapped[dict[str, Any]]
    truth: Mapped[dict[str, Any] | None]
    revealed_at: Mapped[datetime | None]
    verification: Mapped[list[Any] | None]

    iterations: Mapped[list["Iteration"]] = relationship(
        back_populates="study",
        order_by="Iteration.number",
        cascade="all, delete-orphan",
        passive_deletes=True,
    )


class Iteration(Base):
    """One step of a study: a model, how it was reached, how well it fits, and why not.

    Attributes
    ----------
    number : 0 for the comparison of the starting model, then 1, 2, ... in order of storage
    parent : the number of the iteration whose model the change was applied to (None for 0);
        the one before, unless two iterations were requested concurrently
    change : what changed from the parent: effects added and removed, free set, priors, label
    model : the model (effects and every parameter value), ready to POST again
    parameters : every parameter's value, flat (``"Cn_r"``, ``"unsteady_sidewash.F"``)
    fit : the fit result (estimates, standard errors, status); None for iteration 0
    costs : J overall and per channel, and the reduced chi-square, of ``model``; with the
        study's verification records, also ``"verification"``: per record its Jrms and Theil
        coefficients (``app.schemas.study.RecordMatch``)
    failing_bands : the frequency bands where ``model`` fails, ranked
    diagnosis : the diagnosis of ``model``, once asked for
    """

    __tablename__ = "iterations"
    __table_args__ = (UniqueConstraint("study_id", "number", name="uq_iterations_study_number"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    study_id: Mapped[str] = mapped_column(ForeignKey("studies.id", ondelete="CASCADE"), index=True)
    number: Mapped[int]
    parent: Mapped[int | None]
    created_at: Mapped[datetime] = mapped_column(default=utc_now)
    change: Mapped[dict[str, Any]]
    model: Mapped[dict[str, Any]]
    parameters: Mapped[dict[str, Any]]
    fit: Mapped[dict[str, Any] | None]
    costs: Mapped[dict[str, Any]]
    failing_bands: Mapped[list[Any]]
    diagnosis: Mapped[dict[str, Any] | None]

    study: Mapped[Study] = relationship(back_populates="iterations")
