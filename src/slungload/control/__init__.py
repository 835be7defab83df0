"""Controllers: the interface any controller meets, PID, fuzzy PID and the eight-channel cascade."""

from slungload.control.cascade import CascadeConfig, CascadeController
from slungload.control.fuzzy_pid import FuzzyPID, FuzzyPIDConfig
from slungload.control.interface import Controller, ReferencePoint
from slungload.control.pid import PID, PIDConfig, PIDGains

__all__ = [
    "PID",
    "CascadeConfig",
    "CascadeController",
    "Controller",
    "FuzzyPID",
    "FuzzyPIDConfig",
    "PIDConfig",
    "PIDGains",
    "ReferencePoint",
]
