"""What every section of the report is made of: the :class:`Section` (its page blocks and
its numbers for the JSON), and how it says that a result is missing."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from insdesign.reporting.context import NOT_REQUESTED, UNAVAILABLE, Reason, reason_phrase
from insdesign.reporting.document import FAIL_COLOR, NOTE_COLOR, Notice


@dataclass
class Section:
    """Page content and numbers of one report section.

    Attributes
    ----------
    key : str
        Short name, the key of the section in the JSON.
    title : str
        Heading printed on the page (and checked by the tests).
    blocks : list
        Layout blocks.
    numbers : dict
        Every number shown, SI.
    units : dict
        Unit of each entry of ``numbers`` (``"1"`` for ratios).
    unavailable : list of str
        What this section could not show because its analysis is not part of this
        version, and why.
    not_computed : list of str
        What this section could not show although its analysis exists: it could not be
        computed, was infeasible on this turntable, or was not requested; and why.
    """

    key: str
    title: str
    blocks: list = field(default_factory=list)
    numbers: dict[str, Any] = field(default_factory=dict)
    units: dict[str, str] = field(default_factory=dict)
    unavailable: list[str] = field(default_factory=list)
    not_computed: list[str] = field(default_factory=list)

    def put(self, name: str, value: Any, unit: str) -> Any:
        """Record a number (SI) with its unit, and return it.

        Parameters
        ----------
        name : str
            Its key in :attr:`numbers` and :attr:`units` (the JSON's).
        value : Any
            The number [SI] (a float, an array, a list, or text for a label).
        unit : str
            Its SI unit (``"m"``, ``"rad/s"``, ``"N*m"``; ``"1"`` for a ratio, ``""``
            for text).

        Returns
        -------
        Any
            ``value``, unchanged.
        """
        self.numbers[name] = value
        self.units[name] = unit
        return value

    def missing(self, what: str, reason: str) -> None:
        """Say plainly on the page that ``what`` is not shown, and why.

        ``reason`` is a :class:`~insdesign.reporting.context.Reason` (from
        ``ctx.try_get``); its kind picks the wording: 'not available in this version'
        only for an analysis that this version does not have, 'could not be computed',
        'infeasible on this turntable' or 'not computed' otherwise. A plain string
        counts as 'could not be computed'.

        Parameters
        ----------
        what : str
            What is not shown (``"the error budget"``).
        reason : Reason or str
            Why (from ``ctx.try_get``): a :class:`~insdesign.reporting.context.Reason`
            goes to :attr:`unavailable` when its kind is ``"unavailable"``, else to
            :attr:`not_computed`; the page's notice is red unless it was not requested.
        """
        msg = f"{what}: {reason_phrase(reason)}"
        if isinstance(reason, Reason) and reason.kind == UNAVAILABLE:
            self.unavailable.append(msg)
            self.blocks.append(Notice(msg))
        else:
            self.not_computed.append(msg)
            asked_for = getattr(reason, "kind", None) != NOT_REQUESTED
            self.blocks.append(Notice(msg, color=FAIL_COLOR if asked_for else NOTE_COLOR))

    def as_json(self) -> dict:
        return {"title": self.title,
                "status": "partial" if self.unavailable or self.not_computed
                else "complete",
                "numbers": self.numbers, "units": self.units,
                "unavailable": self.unavailable, "not_computed": self.not_computed}
