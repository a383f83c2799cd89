"""Analysis of an arm: :func:`analyze` and its :class:`Report` (one configuration or a batch),
configuration maps and sample statistics."""

from ftpin.analysis.analyze import analyze, iter_analyze, sample_statistics, statistics_of
from ftpin.analysis.errors import (
    NotAnalysedError,
    ScenarioNotAnalysedError,
    SingularReferenceWarning,
    SketchError,
)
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
from ftpin.analysis.statistics import (
    IndexStatistics,
    SampleStatistics,
    batch_statistics,
    image_format,
    plot_histogram,
)
from ftpin.analysis.units import INDEX_NAMES, IndexUnits, index_words, labelled

__all__ = [
    "INDEX_NAMES",
    "MAP_INDICES",
    "AnalysisRequest",
    "ConfigurationMap",
    "FailureResult",
    "IndexStatistics",
    "IndexUnits",
    "MapIndex",
    "NotAnalysedError",
    "Report",
    "SampleStatistics",
    "ScenarioNotAnalysedError",
    "SingularReferenceWarning",
    "SketchError",
    "WorstCaseResult",
    "analyze",
    "batch_statistics",
    "configuration_map",
    "default_failures",
    "fill_matrices",
    "image_format",
    "index_words",
    "iter_analyze",
    "labelled",
    "parse_map_index",
    "plot_histogram",
    "sample_statistics",
    "statistics_of",
]
