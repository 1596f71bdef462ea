"""The time loop of a run: a small controller, its stepping, and its trackers (py-pde's ``Controller``).

:class:`Controller` owns the loop: the stepping (:class:`FixedStepping`, or
:class:`AdaptiveStepping` under error control) takes one step and says whether
it ends on a save time; then each tracker (:mod:`.trackers`) handles the new
state, and may end the run (:class:`~.trackers.FinishRun`) or have the step
redone (:class:`~.trackers.RedoStep`). A Newton failure ends it ``failed``.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..io import RunStatus
from .control import ErrorControl
from .newton import TOLERANCE_RULE, ConvergenceError
from .stopping import STEP_KAPPA
from .trackers import FinishRun, RedoStep


class FixedStepping:
    """Steps of ``dt``, the n-th ending at ``n dt`` exactly; a snapshot every ``save_every`` steps."""

    adaptive = False
    passed = ()          # save times inside the last step (dense output): never, at fixed steps

    def __init__(self, stepper, params, j0):
        self.stepper, self.dt, self.j0 = stepper, params.dt, j0
        self.n_steps, self.save_every = params.n_steps, params.fixed_save_every
        self.total = self.n_steps - j0
        self.describe = f"fixed steps dt={params.dt:g}"
        if stepper.step_error is not None and TOLERANCE_RULE:
            self.describe += f", Newton to {STEP_KAPPA:g} of each step's local error"

    def running(self, j):
        return j < self.n_steps

    def advance(self, j) -> bool:
        """One step; True if its state is a snapshot."""
        self.stepper.step(t_target=(j + 1) * self.dt)
        return (j + 1) % self.save_every == 0 or j + 1 == self.n_steps

    def redo_finer(self) -> bool:
        return False

    def contact_found(self):
        pass

    def progress_done(self, j):
        return j - self.j0

    def t_reached(self, j):
        return j * self.dt

    def state(self) -> dict:
        return {}


class AdaptiveStepping:
    """Error-controlled steps (:class:`~.control.ErrorControl`) that land on the save times.

    The end time is that of the fixed-step run, ``n_steps * dt`` (the same number), so that
    fixed and adaptive runs of one spec have the same snapshot times."""

    adaptive = True

    def __init__(self, stepper, params, resume_state=None):
        self.stepper, self.params = stepper, params
        self.ctl = ErrorControl(params.nodes, params.pressure, params.rtol, params.atol, params.dt_max,
                                compiled=stepper.compiled)
        self.save_dt = params.save_interval
        self.t_final = params.n_steps * params.dt
        self.n_saves = max(1, math.ceil(self.t_final / self.save_dt * (1.0 - 1e-12)))
        self.k_save = int(resume_state["save_index"]) if resume_state is not None else 1
        self.refining = None         # while a contact step is redone: the dt_max to go back to
        self.pre = None              # the stepper before the last step, and its save index
        if resume_state is not None and "refine_dt_max" in resume_state:
            self.refining = float(resume_state["refine_dt_max"])
            self.ctl.dt_max = min(self.ctl.dt_max, params.dt)
        if resume_state is not None and "norm_last_scale" in resume_state:
            # the scale of the last accepted positions, which the next step's Newton tolerance
            # reads (ErrorNorm.newton_tolerance): without it a resumed run computed it from the
            # predictor and could stop one iteration apart (not bit for bit)
            self.ctl.norm.last_scale = float(resume_state["norm_last_scale"])
        self.total = self.t_final
        #: dense output (``params.dense``): the save times strictly inside the last step, whose
        #: frames the recorder interpolates (:meth:`~.bdf2.BDF2Stepper.dense`)
        self.dense, self.passed = bool(params.dense), []
        how = ("snapshots interpolated (BDF2's quadratic, then the length projection) at" if self.dense
               else "snapshots by stepping onto")
        self.describe = (f"error-controlled BDF2, rtol={params.rtol}, {how} the multiples of "
                         f"save_dt={params.save_interval:g}")

    def running(self, j):
        return self.stepper.t < self.t_final

    def save_time(self, k) -> float:
        """The k-th save time (k = 1, 2, ...; the last is ``t_final``)."""
        p = self.params
        if k >= self.n_saves:
            return self.t_final
        if p.save_dt is None:            # the very numbers j * dt of the fixed-step run
            return (k * p.save_every) * p.dt
        return k * self.save_dt

    def advance(self, j) -> bool:
        """One accepted step towards the next save time; True if it landed on it.

        With dense output the step goes towards ``t_final`` past the save times: those inside
        it are left in :attr:`passed`, True if it ended on one."""
        self.pre = (self.stepper.snapshot(), self.k_save)
        target = self.t_final if self.dense else self.save_time(self.k_save)
        self.stepper.step_adaptive(target, self.ctl)
        t, self.passed = self.stepper.t, []
        while self.k_save <= self.n_saves:
            ts = self.save_time(self.k_save)
            if ts > t:
                break
            self.k_save += 1
            if ts == t:
                return True
            self.passed.append(ts)
        return False

    def redo_finer(self) -> bool:
        """Undo a step longer than ``dt`` that ended in contact; steps <= ``dt`` until the contact."""
        st, dt = self.stepper, self.params.dt
        if self.refining is not None or st.log.h_last <= dt * (1 + 1e-9):
            return False
        saved, self.k_save = self.pre
        st.restore(saved, h_max=dt)
        self.refining, self.ctl.dt_max = self.ctl.dt_max, min(self.ctl.dt_max, dt)
        st.log.contact_redone += 1
        return True

    def contact_found(self):
        if self.refining is not None:
            self.ctl.dt_max, self.refining = self.refining, None

    def progress_done(self, j):
        return self.stepper.t

    def t_reached(self, j):
        return self.stepper.t

    def state(self) -> dict:
        out = {"save_index": np.array(self.k_save)}
        if self.refining is not None:
            out["refine_dt_max"] = np.array(self.refining)
        if self.ctl.norm.last_scale is not None:
            out["norm_last_scale"] = np.array(self.ctl.norm.last_scale)
        return out


class Controller:
    """Runs ``stepping`` with ``trackers`` from step ``j0``; :meth:`run` returns ``(status, message)``."""

    def __init__(self, stepper, stepping, work, rec, ring, *, j0, contact_time, base_meta, wall_before):
        self.stepper, self.stepping, self.work, self.rec, self.ring = stepper, stepping, work, rec, ring
        self.j = j0
        self.contact_time = contact_time
        self.base_meta, self.wall_before = base_meta, wall_before
        self.snap = self.hit = False
        self.t_start = time.perf_counter()

    def run(self, trackers, status=RunStatus.COMPLETED, message=""):
        """The loop; ``status`` other than ``completed`` (contact at t = 0) runs no step."""
        if status != RunStatus.COMPLETED:
            return status, message
        wants = [0.0] * len(trackers)
        try:
            while self.stepping.running(self.j):
                self.snap = self.stepping.advance(self.j)
                self.j += 1
                try:
                    for i, tracker in enumerate(trackers):
                        if self.stepper.t >= wants[i]:
                            wants[i] = tracker.handle(self)
                except RedoStep:
                    continue
        except FinishRun as stop:
            return stop.status, stop.message
        except ConvergenceError as exc:
            return RunStatus.FAILED, str(exc)
        return status, message

    def meta(self, status, message):
        return {**self.base_meta, "status": status, "message": message, "contact_time": self.contact_time,
                "steps_done": self.j, "t_reached": self.stepping.t_reached(self.j),
                "newton": self.stepper.stats.as_dict(), "steps": self.stepper.log.as_dict(),
                "wall_time": self.wall_before + time.perf_counter() - self.t_start}

    def partial(self, status, message):
        """The run so far, with everything :func:`~ringbuckle.integrate.run.resume` needs in ``state``."""
        state = dict(self.stepper.get_state())
        state.update(self.work.get_state())
        state["step"] = np.array(self.j)
        state.update(self.stepping.state())
        return self.rec.result(self.ring, self.meta(status, message), state)

    def result(self, status, message):
        """The final :class:`~ringbuckle.io.RunResult` (an interrupted one shows its last state)."""
        st = self.stepper
        if status == RunStatus.INTERRUPTED:
            extra = self.rec.t[-1] != st.t       # show the last state; dropped again on resume
            if extra:
                self.rec.add(st.t, st.z, st.v, self.work.value(st.t, st.z[0], st.z[1]), st)
            result = self.partial(status, message)
            result.state["extra_snapshot"] = np.array(extra)
            return result
        result = self.rec.result(self.ring, self.meta(status, message))
        if status == RunStatus.COMPLETED and self.contact_time is not None:
            result.meta["message"] = f"ran on after self-contact at t={self.contact_time:.6g}"
        return result
