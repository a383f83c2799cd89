"""Analysis of an arm: :func:`analyze` and its :class:`Report`."""

from ftpin.analysis.analyze import analyze, default_failures
from ftpin.analysis.report import FailureResult, Report, WorstCaseResult

__all__ = ["FailureResult", "Report", "WorstCaseResult", "analyze", "default_failures"]
