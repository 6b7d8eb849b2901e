"""The errors of a sweep, shared by its modules: a bad sweep file, a sweep that cannot run."""

from __future__ import annotations

from ..errors import FileFormatError, TaddPostError


class SweepFileError(FileFormatError):
    """A sweep file is not valid: the message names the file and the offending key."""


class SweepError(TaddPostError):
    """A sweep cannot be run or reported (busy folder, changed cases, nothing finished...)."""
