"""The filter's quadratic program over joint velocities, and its solvers.

``qp_problem`` is the problem (built apart from its solution, so it can be inspected),
``row_reduction`` drops the rows that cannot bind and scales the rest, ``active_set_qp`` is
semsafe's compiled dual active-set solver, ``daqp_adapter`` the one call of daqp, ``qp_solvers``
the backend registry (with the active-set solver refereed by daqp), ``qp_solution`` what every
backend returns and ``solution_check`` the check of a solution against its rows.
"""

from semsafe.control.qp.qp_problem import QPProblem
from semsafe.control.qp.qp_solution import QPSolution
from semsafe.control.qp.qp_solvers import SOLVERS, installed_solvers, make_backend, solve_qp

__all__ = ["SOLVERS", "QPProblem", "QPSolution", "installed_solvers", "make_backend", "solve_qp"]
