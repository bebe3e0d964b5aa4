"""Experiments at scale: a run is a small picklable :class:`RunSpec`; :func:`expand` builds a sweep's specs (a grid
of ``--set`` values times seeds); :func:`run_sweep` runs them in-process, on local worker processes or on a Dask
cluster into a :class:`ResultStore` (SQLite, a row per run, written as it finishes, rerun-safe); :func:`summarize`
groups rows by grid cell with the mean and 95 % confidence interval of each metric (:func:`mean_ci`)."""

from motesim.experiments.spec import KINDS, RunSpec, SweepError, expand
from motesim.experiments.store import STATUSES, TIMING_COLUMNS, ResultStore, strip_timing
from motesim.experiments.summary import mean_ci, summarize
from motesim.experiments.sweep import default_jobs, run_sweep

__all__ = ["KINDS", "STATUSES", "TIMING_COLUMNS", "ResultStore", "RunSpec", "SweepError", "default_jobs", "expand",
           "mean_ci", "run_sweep", "strip_timing", "summarize"]
