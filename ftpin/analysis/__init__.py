"""Analysis of an arm: :func:`analyze` and its :class:`Report` (one configuration) or
:class:`BatchReport` (many), configuration maps and sample statistics."""

from ftpin.analysis.analyze import SingularReferenceWarning, analyze
from ftpin.analysis.batch import analyze_batch, iter_analyze
from ftpin.analysis.batch_indices import BatchIndices
from ftpin.analysis.batch_report import BatchFailureResult, BatchReport, BatchWorstCase
from ftpin.analysis.maps import (
    MAP_INDICES,
    ConfigurationMap,
    MapIndex,
    configuration_map,
    parse_map_index,
)
from ftpin.analysis.matrices import fill_matrices
from ftpin.analysis.report import FailureResult, Report, WorstCaseResult
from ftpin.analysis.request import AnalysisRequest, default_failures
from ftpin.analysis.stats import (
    IndexStatistics,
    SampleStatistics,
    batch_statistics,
    image_format,
    plot_histogram,
    sample_statistics,
    statistics_of,
)

__all__ = [
    "MAP_INDICES",
    "AnalysisRequest",
    "BatchFailureResult",
    "BatchIndices",
    "BatchReport",
    "BatchWorstCase",
    "ConfigurationMap",
    "FailureResult",
    "IndexStatistics",
    "MapIndex",
    "Report",
    "SampleStatistics",
    "SingularReferenceWarning",
    "WorstCaseResult",
    "analyze",
    "analyze_batch",
    "batch_statistics",
    "configuration_map",
    "default_failures",
    "fill_matrices",
    "image_format",
    "iter_analyze",
    "parse_map_index",
    "plot_histogram",
    "sample_statistics",
    "statistics_of",
]
