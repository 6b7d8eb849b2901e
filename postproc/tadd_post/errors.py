"""Exceptions of tadd_post: every one names the file and says what was wrong with it."""

from __future__ import annotations

import os
from typing import Optional, Union

PathLike = Union[str, "os.PathLike[str]"]


class TaddPostError(Exception):
    """Base class of every error raised by tadd_post."""


class FileFormatError(TaddPostError):
    """A file is missing, empty, truncated, or not the kind of file expected.

    The message always starts with the file name, and with the line number when one is known.
    """

    def __init__(self, path: PathLike, problem: str, line: Optional[int] = None):
        self.path = os.fspath(path)
        self.problem = problem
        self.line = line
        where = self.path if line is None else f"{self.path}, line {line}"
        super().__init__(f"{where}: {problem}")


class MissingFileError(FileFormatError):
    """A file that should be there is not."""

    def __init__(self, path: PathLike, what: str = "file"):
        super().__init__(path, f"{what} not found")


class EmptyFileError(FileFormatError):
    """A file exists but holds nothing to read."""


class TruncatedFileError(FileFormatError):
    """A file stops in the middle of a record (a run still going, a full disk, a killed job)."""


class ForeignFileError(FileFormatError):
    """A file is not the kind of file the reader was asked to read."""


class ExperimentDataError(FileFormatError):
    """An experiment CSV does not follow the documented format (data/experiments/README.md)."""


class RunFolderError(TaddPostError):
    """A run folder lacks what the decks/in.tadd contract promises, or contradicts itself."""

    def __init__(self, run_dir: PathLike, problem: str):
        self.run_dir = os.fspath(run_dir)
        super().__init__(f"{self.run_dir}: {problem}")


class AnalysisError(TaddPostError):
    """An analysis cannot be done with the data given (e.g. a time window with too few points)."""


class CalibrationError(TaddPostError):
    """The abrasive scale cannot be calibrated from the runs and the experiment series given."""
