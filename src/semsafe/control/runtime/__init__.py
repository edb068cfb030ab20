"""Running the filter on a robot: the certified loop (read the state, certify, send; zero on a
missed deadline, a stale state or a lost connection), its session log, and differential IK
from an end-effector twist to the joint-velocity command the filter certifies.
"""

from semsafe.control.runtime.certified_loop import CertifiedLoop, LoopStep
from semsafe.control.runtime.diff_ik import DifferentialIK
from semsafe.control.runtime.session_log import SessionLog, load_session

__all__ = ["CertifiedLoop", "DifferentialIK", "LoopStep", "SessionLog", "load_session"]
