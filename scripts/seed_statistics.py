"""The statistics over seeds that the study scripts share (scripts/timestep-study.py,
scripts/run-length-study.py): a mean and its standard error. Standard library only."""
import math


def mean(values):
    return sum(values) / len(values)


def standard_error(values):
    """The standard error of the mean over `values` (one per seed); None with fewer than 2."""
    n = len(values)
    if n < 2:
        return None
    m = mean(values)
    return math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1) / n)
