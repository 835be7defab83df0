"""Controllers: PID, fuzzy PID and the eight-channel cascade."""

# --- PID and fuzzy PID (issue 3) -------------------------------------------
from slungload.control.fuzzy_pid import FuzzyPID, FuzzyPIDConfig
from slungload.control.pid import PID, PIDConfig, PIDGains

__all__ = ["PID", "FuzzyPID", "FuzzyPIDConfig", "PIDConfig", "PIDGains"]
# --- end PID and fuzzy PID ---------------------------------------------------
