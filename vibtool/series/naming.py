"""How a family of logs names its columns: the conventions column choice and time parsing ask.

Logs of one kind share naming habits: which names mean the time column, a
unit written at the end of a name (``time_ms``), looser spellings that should
still find a column, which column holds message header stamps, and a time
column under which an empty signal cell means "no sample in this row" rather
than a missing value. :mod:`vibtool.series` knows none of these habits: it asks
a :class:`ColumnNaming`. The plain naming it uses by default
(:data:`PLAIN_NAMING`) knows only the names in :attr:`ColumnNaming.time_names`,
in any case; the readers define the naming of the logs they read (see
:mod:`vibtool.readers.tabular.dialects`).
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["PLAIN_NAMING", "ColumnNaming"]


class ColumnNaming:
    """Plain naming conventions; subclass and override them for a family of logs.

    Attributes
    ----------
    time_names : tuple of str
        Lower-case names taken as the time column when none is named, in the
        order messages list them.
    header_stamp_example : str
        A name of a header-stamp column, for the message when none is found.
    """

    time_names: tuple[str, ...] = ("time", "t", "timestamp")
    header_stamp_example: str = "header.stamp"

    def is_time_name(self, name: str) -> bool:
        """Whether ``name`` is taken as a time column's name: one of :attr:`time_names`.

        Parameters
        ----------
        name : str
            A column name; spaces around it and case do not count.

        Returns
        -------
        bool
        """
        return str(name).strip().lower() in self.time_names

    def unit_from_name(self, name: str) -> str | None:
        """The time unit (``s``, ``ms``, ``us`` or ``ns``) written in ``name``, if any.

        Parameters
        ----------
        name : str
            A time column's name.

        Returns
        -------
        str or None
            None here: plain names carry no unit.
        """
        return None

    def aliases(self, names: Sequence[str], key: str) -> list[str]:
        """The columns ``key`` names although it is none of ``names`` in any case.

        Parameters
        ----------
        names : sequence of str
            The column names.
        key : str
            What the user asked for.

        Returns
        -------
        list of str
            The columns it could mean (several make it ambiguous); none here.
        """
        return []

    def header_stamps(self, names: Sequence[str]) -> list[str]:
        """The columns that can hold message header stamps (``time_source='header'``).

        Parameters
        ----------
        names : sequence of str
            The column names.

        Returns
        -------
        list of str
            Here the columns called ``header.stamp`` in any case.
        """
        return [n for n in names if str(n).strip().lower() == "header.stamp"]

    def sparse_rows(self, time_name: str | None) -> str | None:
        """Why an empty signal cell is no sample under time column ``time_name``, or None.

        Some exports write a row for each sample of any of several signals and
        leave the other signals' cells empty. Under such a time column the rows
        whose signal cell is empty are skipped rather than given to the NaN
        policy, and the note about them quotes this reason.

        Parameters
        ----------
        time_name : str or None
            The time column used (None when times come from a rate).

        Returns
        -------
        str or None
            None here: an empty cell is a missing value.
        """
        return None


#: What :mod:`vibtool.series` assumes when it is given no naming.
PLAIN_NAMING = ColumnNaming()
