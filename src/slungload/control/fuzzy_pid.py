"""Fuzzy PID: a PID whose gains a Mamdani fuzzy tuner corrects at every step (seed 2.2).

At each step, with ``e`` the error and ``de/dt`` its (filtered) rate, as
computed by :class:`~slungload.control.pid.PID`::

    e_q  = clip(ke  * e,     universe of the tuner's first input)
    ec_q = clip(kec * de/dt, universe of the tuner's second input)
    (dKp, dKi, dKd) = tuner(e_q, ec_q)
    Kp = max(Kp0 + scale_kp * dKp, 0)      (likewise Ki, Kd)

and the step proceeds as a PID with these gains (Che et al., section 2.2: K = K0 + dK).
The clamp at zero keeps every gain non-negative, so the loop never changes
sign; it is only active when a correction exceeds its initial gain.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from slungload.control.channel import (
    INFERENCE_MODES,
    KIND_FUZZY,
    ChannelBank,
    TunerPacked,
    pack_tuner,
)
from slungload.control.pid import PID, PIDConfig, PIDGains, pid_bank
from slungload.errors import ConfigError
from slungload.fuzzy import FuzzyEngine, paper_tuner

__all__ = ["FuzzyPID", "FuzzyPIDConfig"]


@dataclass(frozen=True)
class FuzzyPIDConfig:
    """Configuration of a :class:`FuzzyPID`.

    Parameters
    ----------
    pid : PIDConfig
        Limits, derivative options and the initial gains K0 = (Kp0, Ki0, Kd0), all >= 0.
    ke : float
        Quantisation factor of the error, tuner units per error unit (> 0).
    kec : float
        Quantisation factor of the error rate, tuner units per (error unit / s) (> 0).
    scale_kp, scale_ki, scale_kd : float
        Physical gain change per unit of the tuner's dKp, dKi, dKd output (>= 0).
    tuner : FuzzyEngine, optional
        Two inputs (e, ec) and three outputs (dKp, dKi, dKd, in that order);
        ``None`` uses :func:`slungload.fuzzy.paper_tuner`.
    inference : {"exact", "table"}
        Exact Mamdani inference every step, or bilinear interpolation in the
        tuner's query table (:mod:`slungload.fuzzy.table`).

    """

    pid: PIDConfig
    ke: float
    kec: float
    scale_kp: float
    scale_ki: float
    scale_kd: float
    tuner: FuzzyEngine | None = None
    inference: str = "exact"

    def __post_init__(self) -> None:
        if self.inference not in INFERENCE_MODES:
            raise ConfigError(
                f"FuzzyPIDConfig.inference must be one of {', '.join(INFERENCE_MODES)}, "
                f"got {self.inference!r}"
            )
        if not isinstance(self.pid, PIDConfig):
            raise ConfigError(f"FuzzyPIDConfig.pid must be a PIDConfig, got {self.pid!r}")
        g = self.pid.gains
        if min(g.kp, g.ki, g.kd) < 0.0:
            raise ConfigError(f"FuzzyPIDConfig: initial gains must be >= 0, got {g}")
        for name in ("ke", "kec", "scale_kp", "scale_ki", "scale_kd"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ConfigError(f"FuzzyPIDConfig.{name} must be a finite number, got {v!r}")
            if v < 0.0 or (name in ("ke", "kec") and v == 0.0):
                allowed = "> 0" if name in ("ke", "kec") else ">= 0"
                raise ConfigError(f"FuzzyPIDConfig.{name} must be {allowed}, got {v}")
            object.__setattr__(self, name, float(v))
        if self.tuner is not None:
            t = self.tuner
            if not isinstance(t, FuzzyEngine):
                raise ConfigError(f"FuzzyPIDConfig.tuner must be a FuzzyEngine, got {t!r}")
            if len(t.inputs) != 2 or len(t.outputs) != 3:
                raise ConfigError(
                    "FuzzyPIDConfig.tuner needs 2 inputs (e, ec) and 3 outputs (dKp, dKi, dKd); "
                    f"got inputs {t.input_names} and outputs {t.output_names}"
                )


class FuzzyPID(PID):
    """PID whose gains are ``max(K0 + scale * dK(e_q, ec_q), 0)`` at every step.

    Same interface and attributes as :class:`~slungload.control.pid.PID`
    (``reset``, ``update``, ``p_term``, ``i_term``, ``d_term``, ``gains``,
    ``error``, ``error_rate``), plus ``e_q``, ``ec_q`` (the tuner's inputs)
    and ``delta_gains`` (the physical corrections ``scale * dK`` of the last step).
    The step is :func:`slungload.control.channel.channel_update`.
    """

    def __init__(self, config: FuzzyPIDConfig) -> None:
        if not isinstance(config, FuzzyPIDConfig):
            raise ConfigError(f"FuzzyPID needs a FuzzyPIDConfig, got {config!r}")
        self.fuzzy_config = config
        self.tuner = config.tuner if config.tuner is not None else paper_tuner()
        super().__init__(config.pid)

    def _bank(self) -> ChannelBank:
        c = self.fuzzy_config
        return pid_bank(c.pid)._replace(
            kind=np.array([KIND_FUZZY], dtype=np.int64),
            ke=np.array([c.ke]),
            kec=np.array([c.kec]),
            scale=np.array([[c.scale_kp, c.scale_ki, c.scale_kd]]),
        )

    def _tuner(self) -> TunerPacked:
        return packed_tuner(self.tuner, self.fuzzy_config.inference)

    def reset(self) -> None:
        """Forget the integral, the derivative history and the diagnostics."""
        super().reset()
        self.e_q = 0.0
        self.ec_q = 0.0
        self.delta_gains = PIDGains(0.0, 0.0, 0.0)

    def _gains_used(self) -> PIDGains:
        mem, c = self.memory, self.fuzzy_config
        self.e_q, self.ec_q = (float(v) for v in mem.quantised[0])
        dkp, dki, dkd = (float(v) for v in mem.dk)
        self.delta_gains = PIDGains(c.scale_kp * dkp, c.scale_ki * dki, c.scale_kd * dkd)
        kp, ki, kd = (float(v) for v in mem.used[0])
        return PIDGains(kp, ki, kd)


@lru_cache(maxsize=16)
def packed_tuner(tuner: FuzzyEngine, inference: str) -> TunerPacked:
    """``tuner`` packed for the channel kernel, one object per (tuner, inference mode)."""
    return pack_tuner(tuner, inference)
