"""Monte Carlo studies of a design: region of attraction, robustness, success over trials, and
the design as it would meet a real rig (``perturbed``: every model factor scaled at once,
each uniformly within ±10 %, the encoders quantised and noisy, the input one sample late).

The study's four jobs, one module each: :mod:`~pendsim.studies.plan` (its runs as plain
data, cut into chunks), :mod:`~pendsim.studies.run` (the chunks run here or on Dask),
:mod:`~pendsim.studies.statistics` (its figures) and :mod:`~pendsim.studies.pictures`
(``runs.csv``, ``summary.json`` and ``study.png``).
"""

from pendsim.studies.pictures import plot_study, write_study
from pendsim.studies.plan import (
    CHUNK,
    FACTOR_UNITS,
    PERTURBED_SPREAD,
    STUDIES,
    TRIAL_SIZES,
    Chunk,
    RunSpec,
    StudyPlan,
    design_start,
    plan_study,
    robustness_factors,
)
from pendsim.studies.run import (
    OUTCOMES,
    StudyResult,
    check_address,
    chunk_law,
    chunk_model,
    connect,
    run_chunk,
    run_study,
)
from pendsim.studies.statistics import Z95, crossing, linear_estimate, summarize, wilson_interval

__all__ = [
    "CHUNK",
    "FACTOR_UNITS",
    "OUTCOMES",
    "PERTURBED_SPREAD",
    "STUDIES",
    "TRIAL_SIZES",
    "Z95",
    "Chunk",
    "RunSpec",
    "StudyPlan",
    "StudyResult",
    "check_address",
    "chunk_law",
    "chunk_model",
    "connect",
    "crossing",
    "design_start",
    "linear_estimate",
    "plan_study",
    "plot_study",
    "robustness_factors",
    "run_chunk",
    "run_study",
    "summarize",
    "wilson_interval",
    "write_study",
]
