"""Parameter sweeps: a sweep file (base scenario + axes) expanded into runs, each run one simulation
in its own process (local pool or a dask.distributed cluster), results written run by run."""

from sandbox.sweep.spec import Sweep, load_sweep
from sandbox.sweep.execute import run_sweep

__all__ = ["Sweep", "load_sweep", "run_sweep"]
