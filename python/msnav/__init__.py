"""msnav's results in Python: read a results file, its statistics, figures and report.

    import msnav
    res = msnav.load("results/smoke.h5")     # a run's, a shard's or a merged file
    res.trials                               # pandas DataFrame, one row per trial/episode
    res.trajectory(0)                        # DataFrame: step, x, y, heading, dominant
    res.reward_map("env1_open", "large")     # ny x nx numpy array

Saved networks (msnav map): msnav.load_networks("networks.h5").network("env1_open")
gives each scale's weights (module networks).

Modules: results (reading), maps (worlds and map sets), networks (network files), stats (the statistics, on
any DataFrame slice), figures / map_figures / learning_figures, report (Markdown),
analysis (what scripts/analyze.py runs). Without installing: PYTHONPATH=python, or
scripts/install-python-path once (it writes a .pth file for Debian's python3).
"""

from .maps import MapSet, World
from .networks import Networks, NetworksError, load_networks
from .results import FILE_TYPE, FORMAT_VERSIONS, Results, ResultsError, load

__all__ = ["load", "Results", "ResultsError", "MapSet", "World", "FILE_TYPE",
           "FORMAT_VERSIONS", "load_networks", "Networks", "NetworksError"]
