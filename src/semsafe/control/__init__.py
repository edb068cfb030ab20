"""Control: barrier rows, the QP over joint velocities, and the filter that certifies commands.

* ``barriers``: barrier kinds, each one file with its parameter table and compiled row
  function; the one row pass over every kind; provenance, class-K functions, margins and the
  builder of a scene's constraint set.
* ``qp``: the quadratic program (built apart from its solution), the row reduction, the
  compiled active-set solver, the daqp adapter and the backend registry.
* ``certifier``: ``SafetyFilter`` (orchestration), the problem it builds at a state, the
  certification of a solution, the loop state, recovery and the filter of a safety map.
* ``runtime``: the certified control loop, its session log and differential IK.

Lower sub-packages never import higher ones: barriers -> qp; certifier -> barriers, qp;
runtime -> certifier.
"""
