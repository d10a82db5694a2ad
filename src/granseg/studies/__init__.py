"""Work-precision studies and the stability map of the ADS and FEM solvers.

Modules: :mod:`~granseg.studies.work_precision` (error against run time: ADS schemes on exact
solutions and on the lens drum against a fine reference, the FEM drum over mesh levels and the
propagation of its velocity error into the steady c_s centre-line profile, the equal-wall-time
error ratio of the default and the paper's scheme) and :mod:`~granseg.studies.stability` (a
matrix of stiff and extreme cases, each row one run with its bounded / conservative / converged
verdict, time to solution and failure message). Both return plain row dicts; ``write_csv``
writes them.
"""

from .common import write_csv

__all__ = ["write_csv"]
