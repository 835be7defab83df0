"""One run of a scenario: build it, fly it on the right loop, return its record."""

from __future__ import annotations

import math
import traceback
from dataclasses import replace
from types import TracebackType
from typing import Any

import numpy as np

from slungload.control.interface import CompiledController, Controller
from slungload.control.kernels import has_kernel
from slungload.model.plant import SLACK
from slungload.sim.build import RunSetup, build_run
from slungload.sim.gusts import air_gust_velocities
from slungload.sim.loop import (
    COL_TENSION,
    N_SIGNALS,
    RUNNING,
    FullMemory,
    FullPlant,
    closed_loop,
    new_loop_memory,
    python_loop,
)
from slungload.sim.scenario import Scenario
from slungload.sim.simulator import (
    STATUS_BY_CODE,
    ExitStatus,
    RunRecord,
    failure_reason,
    slack_intervals,
)

__all__ = ["fly", "run_record"]


class UpdateTrace:
    """For one run, shadow a controller's ``update`` to keep the traceback of what it raises.

    The loop turns an exception of ``update`` into ``controller_error`` and its one-line
    reason; this keeps the lines that lead to it (``--debug`` shows them). The wrapper
    is an instance attribute, so the controller's class, name and other attributes are
    untouched; an object that refuses it (``__slots__``, frozen) runs unwrapped.
    """

    def __init__(self, controller: Any) -> None:
        self.controller, self.text = controller, ""
        self._own: dict[str, Any] | None = None

    def __enter__(self) -> UpdateTrace:
        update = self.controller.update

        def traced(*args: Any, **kwargs: Any) -> Any:
            try:
                return update(*args, **kwargs)
            except Exception as exc:
                tb = exc.__traceback__.tb_next if exc.__traceback__ is not None else None
                self.text = "".join(traceback.format_exception(type(exc), exc, tb))
                raise

        try:
            own = vars(self.controller)
            self._own = {"update": own["update"]} if "update" in own else {}
            self.controller.update = traced
        except (AttributeError, TypeError):  # no __dict__, __slots__, or frozen
            self._own = None
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if self._own is None:
            return
        if "update" in self._own:
            self.controller.update = self._own["update"]
        else:
            del self.controller.update


def run_record(scenario: Scenario, controller: Controller | None = None) -> RunRecord:
    """The raw record of one run of ``scenario`` (``controller`` replaces its own).

    A controller with a compiled step (every built-in kind but the MPC, and any object
    whose ``compiled()`` returns a :class:`~slungload.control.interface.CompiledController`)
    runs in the compiled loop (``simulation.engine = "compiled"``, the default) or
    through the Python loop (``"python"``); any other controller is called from
    Python, between the same compiled plant kernels.
    """
    setup = build_run(scenario, controller)
    compiled = scenario.simulation.engine == "compiled"
    return fly(setup, compiled, air_gust_velocities(scenario, setup.control_period))


CHUNK_PERIODS = 1000
"""Controller periods per call of the compiled loop: between two calls a pending
interrupt (Ctrl-C) is seen, so a long run stops within a fraction of a second."""


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C during a run; ``record`` holds the run up to the last finished period."""

    def __init__(self, record: RunRecord) -> None:
        super().__init__(f"interrupted at t = {record.t[-1] if len(record.t) else 0.0:.3f} s")
        self.record = record


def compiled_form(controller: object) -> CompiledController | None:
    """The controller's :class:`CompiledController`, or None where it has none."""
    method = getattr(controller, "compiled", None)
    if not callable(method):
        return None
    form = method()
    if form is None:
        return None
    if not isinstance(form, CompiledController) or not has_kernel(form.params):
        raise TypeError(
            f"{type(controller).__name__}.compiled() must return a CompiledController whose "
            "params have a kernel registered with slungload.control.kernels.register_kernel"
        )
    return form


def fly(setup: RunSetup, compiled: bool = True, air_gusts: np.ndarray | None = None) -> RunRecord:
    """Fly ``setup``; ``compiled`` runs a controller with a compiled step in the compiled loop.

    ``air_gusts`` (n_control + 1, 3; m/s): the air's gust velocity per control period
    (:func:`~slungload.sim.gusts.air_gust_velocities`; needs the full plant's air).

    Raises
    ------
    RunInterrupted
        On Ctrl-C, with the record up to the last finished period (status
        ``interrupted``).
    """
    run = setup.packed()
    traj = setup.trajectory.packed()
    data = np.full((run.n_control + 1, N_SIGNALS), np.nan)
    ctrl = setup.controller
    full = setup.full_packed() if setup.full_plant else None
    if air_gusts is not None:
        if full is None or setup.plant_options.air is None:
            raise ValueError("fly: air_gusts need the full plant with air ([air] on)")
        if air_gusts.shape != (run.n_control + 1, 3):
            raise ValueError(
                f"fly: air_gusts must have shape {(run.n_control + 1, 3)}, got {air_gusts.shape}"
            )
        full = full._replace(has_air_gust=True, air_gusts=np.ascontiguousarray(air_gusts))
    plant = setup.plant_bundle(full)
    fmem = plant.memory if isinstance(plant, FullPlant) else None
    form = compiled_form(ctrl) if compiled and setup.integrator == "rk4" else None
    mem = new_loop_memory()
    rows, code, reason, raised = 0, RUNNING, "", ""
    try:
        if form is not None:
            outputs, gains = form.signals()
            k = 0
            while code == RUNNING:
                rows, code = closed_loop(
                    run, plant, traj, form.params, form.memory, outputs, gains, mem, data,
                    k, k + CHUNK_PERIODS,
                )  # fmt: skip
                k += CHUNK_PERIODS
        else:
            with UpdateTrace(ctrl) as trace:
                rows, code, reason = python_loop(
                    run, plant, traj, ctrl, data, setup.integrator, mem
                )
            raised = trace.text
    except KeyboardInterrupt:
        done = _finished_rows(data)
        t = np.arange(done, dtype=np.float64) * run.period
        record = RunRecord(
            t, data[:done].copy(), ExitStatus.INTERRUPTED, "interrupted (Ctrl-C)",
            slack_intervals(t, data[:done, COL_TENSION]), events=_events(fmem),
        )  # fmt: skip
        raise RunInterrupted(record) from None
    t = np.arange(rows, dtype=np.float64) * run.period
    if rows < data.shape[0]:
        data = data[:rows].copy()
    status = STATUS_BY_CODE[int(code)]
    if status is ExitStatus.SLACK_CABLE:
        reason = f"cable went slack (tension {data[-1, COL_TENSION]:.3g} N) at t = {t[-1]:.3f} s"
    elif status not in (ExitStatus.COMPLETED, ExitStatus.CONTROLLER_ERROR):
        ref = setup.trajectory.reference(float(t[-1])).position
        safety = setup.safety
        if fmem is not None and int(fmem.mode[0]) == SLACK:
            safety = replace(safety, beta_max=math.inf)  # no swing angles in free flight
        bad = failure_reason(float(t[-1]), data[-1, :16], np.array(ref), safety)
        reason = bad[1] if bad is not None else f"stopped at t = {t[-1]:.3f} s"
    return RunRecord(
        t, data, status, reason, slack_intervals(t, data[:, COL_TENSION]), events=_events(fmem),
        traceback=raised if status is ExitStatus.CONTROLLER_ERROR else "",
    )  # fmt: skip


def _events(fmem: FullMemory | None) -> np.ndarray:
    """The cable events logged in ``fmem`` (none without the full plant)."""
    if fmem is None:
        return np.zeros((0, 4))
    return fmem.event_log[: min(int(fmem.n_events[0]), fmem.event_log.shape[0])].copy()


def _finished_rows(data: np.ndarray) -> int:
    """Rows of ``data`` written whole (every row is written at once, time first)."""
    written = ~np.isnan(data[:, 0])
    return int(np.argmin(written)) if not written.all() else int(data.shape[0])
