"""Analysis of an arm: :func:`analyze` and its :class:`Report` (one configuration) or
:class:`BatchReport` (many), configuration maps and sample statistics."""

from ftpin.analysis.analyze import analyze, default_failures
from ftpin.analysis.batch import (
    BatchFailureResult,
    BatchIndices,
    BatchReport,
    BatchWorstCase,
    analyze_batch,
    fill_matrices,
    iter_analyze,
)
from ftpin.analysis.maps import (
    MAP_INDICES,
    ConfigurationMap,
    MapIndex,
    configuration_map,
    parse_map_index,
)
from ftpin.analysis.report import FailureResult, Report, WorstCaseResult
from ftpin.analysis.stats import (
    IndexStatistics,
    SampleStatistics,
    batch_statistics,
    plot_histogram,
    sample_statistics,
    statistics_of,
)

__all__ = [
    "MAP_INDICES",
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
    "WorstCaseResult",
    "analyze",
    "analyze_batch",
    "batch_statistics",
    "configuration_map",
    "default_failures",
    "fill_matrices",
    "iter_analyze",
    "parse_map_index",
    "plot_histogram",
    "sample_statistics",
    "statistics_of",
]
