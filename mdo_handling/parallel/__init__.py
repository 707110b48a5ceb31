"""Scale-out: a study's independent units over local worker processes or MPI ranks.

* :mod:`~mdo_handling.parallel.execution`: the run's parallel settings (``--workers``, the
  MPI world) as a context the study kinds read.
* :mod:`~mdo_handling.parallel.mpi`: whether the process was started by ``mpirun``, the
  communicators (mpi4py, optional: the ``.[mpi]`` extra) and the clear error without it.
* :mod:`~mdo_handling.parallel.units`: :func:`run_units` runs a list of independent units
  serially, over a local process pool (:mod:`~mdo_handling.parallel.local`) or over MPI
  ranks (:mod:`~mdo_handling.parallel.ranks`); the parent (rank 0) alone writes the run
  folder and prints the merged progress.

Inside one GA solve the rows of a generation are split over the ranks of the Problem's
communicator by :class:`~mdo_handling.ga.driver.GADriver` itself
(:mod:`mdo_handling.ga.evaluation`).
"""

from mdo_handling.parallel.execution import Execution, check_workers, current, executing
from mdo_handling.parallel.units import Unit, prepare_units, run_units

__all__ = ["Execution", "Unit", "check_workers", "current", "executing", "prepare_units",
           "run_units"]
