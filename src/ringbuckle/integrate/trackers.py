"""Trackers of a run (py-pde's ``trackers``): each is called after every accepted step.

The :class:`~ringbuckle.integrate.controller.Controller` calls
``tracker.handle(ctl)`` for each tracker in turn after a step; ``handle``
returns the next time t it wants to be called (``ctl.t`` or less: at the
next step), and ends the run by raising :class:`FinishRun` (a
``StopIteration``, whose status the controller records) or asks for the step
to be redone more finely by raising :class:`RedoStep`. The order of the list
is the order of the work after a step: contact watch, recorder (snapshots and
load work), contact stop, progress, signals, checkpoints.
"""

from __future__ import annotations

import signal
import time

import numpy as np

from ..io import OutputError, RunResult, RunStatus
from ..model import contact as contact_mod
from ..model import energy as energy_mod
from ..model.physics import DiscreteRing


class FinishRun(StopIteration):
    """Raised by a tracker to end the run with ``status`` (a :class:`~ringbuckle.io.RunStatus`) and ``message``."""

    def __init__(self, status, message):
        super().__init__(message)
        self.status, self.message = status, message


class RedoStep(Exception):
    """Raised by a tracker when the step just taken was undone (to be redone more finely)."""


class Tracker:
    """The base: called after every step."""

    def handle(self, ctl) -> float:  # pragma: no cover - abstract
        raise NotImplementedError


class ContactTracker(Tracker):
    """Watches for self-contact (:class:`~ringbuckle.model.contact.ContactWatch`) until the first one.

    A contact inside an error-controlled step longer than ``dt`` makes the stepping redo that
    step with steps <= ``dt`` (:meth:`AdaptiveStepping.redo_finer`), so the contact time is
    resolved as finely as in the fixed-step run."""

    def __init__(self, contact_distance):
        self.watch = contact_mod.ContactWatch(contact_distance)

    def handle(self, ctl):
        ctl.hit = False
        if ctl.contact_time is None and self.watch(ctl.stepper.z[0], ctl.stepper.z[1]):
            if ctl.stepping.redo_finer():
                ctl.j -= 1
                raise RedoStep
            ctl.contact_time = ctl.stepper.t
            ctl.hit = True
            ctl.stepping.contact_found()
        return ctl.stepper.t


class RecorderTracker(Tracker):
    """The load work over the step, and a snapshot at each save time and at the first contact.

    With dense output (``AdaptiveStepping.passed``) the save times inside the step are
    recorded first, each from the scheme's interpolant (:meth:`~.bdf2.BDF2Stepper.dense`)
    with its positions put on the length constraint
    (:meth:`~ringbuckle.integrate.newton.BandedNewton.project`), so that a frame's length
    error is at rounding like a stepped level's; its load work is the trapezoid from the
    step's start (:meth:`~ringbuckle.model.energy.LoadWork.deferred_at`)."""

    def handle(self, ctl):
        st = ctl.stepper
        for t in ctl.stepping.passed:
            z, v = st.dense(t)
            z = st.newton.project(z)
            work, pressure = ctl.work.deferred_at(t, z[0], z[1])
            ctl.rec.add(t, z, v, work, st, pressure=pressure)
        # after the contact check: a redone contact step must not count its load work twice
        ctl.work.advance(st.t, st.z[0], st.z[1])
        if ctl.snap or ctl.hit:
            work, pressure = ctl.work.deferred(st.t)
            ctl.rec.add(st.t, st.z, st.v, work, st, pressure=pressure)
        return st.t


class ContactStop(Tracker):
    """Ends the run at the first self-contact unless ``continue_after_contact``."""

    def __init__(self, go_on):
        self.go_on = go_on

    def handle(self, ctl):
        if ctl.hit and not self.go_on:
            raise FinishRun(RunStatus.CONTACT, f"self-contact at t={ctl.contact_time:.6g}")
        return ctl.stepper.t


class ProgressTracker(Tracker):
    """The progress line (:class:`~ringbuckle.progress.ProgressBar`), ``t=`` the time reached."""

    def __init__(self, bar):
        self.bar = bar

    def handle(self, ctl):
        self.bar.update(ctl.stepping.progress_done(ctl.j), f"t={ctl.stepper.t:.4g}")
        return ctl.stepper.t


class SignalTracker(Tracker):
    """Ends the run after the step in which SIGINT/SIGTERM arrived (:class:`_Interrupt`)."""

    def __init__(self, intr):
        self.intr = intr

    def handle(self, ctl):
        if self.intr.signal is not None:
            raise FinishRun(RunStatus.INTERRUPTED, f"stopped by {self.intr.signal} at t={ctl.stepper.t:.6g}")
        return ctl.stepper.t


class CheckpointTracker(Tracker):
    """Writes the run so far to ``out`` every ``seconds`` of wall time (insurance: a failure warns)."""

    def __init__(self, out, seconds, log):
        self.out, self.seconds, self.log = out, seconds, log
        self.last = time.perf_counter()

    def handle(self, ctl):
        if time.perf_counter() - self.last > self.seconds:
            try:
                ctl.partial(RunStatus.INTERRUPTED, f"checkpoint at t={ctl.stepper.t:.6g} (run in progress)").save(self.out)
            except OutputError as exc:
                print(f"ringbuckle: warning: checkpoint not written: {exc}", file=self.log)
            self.last = time.perf_counter()
        return ctl.stepper.t


class _Interrupt:
    """SIGINT/SIGTERM set a flag; the loop stops at the end of the current step."""

    def __init__(self):
        self.signal = None
        self._old = {}

    def __enter__(self):
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                self._old[sig] = signal.signal(sig, self._handler)
            except ValueError:           # not the main thread
                pass
        return self

    def _handler(self, signum, frame):
        self.signal = signal.Signals(signum).name

    def __exit__(self, *exc):
        for sig, old in self._old.items():
            signal.signal(sig, old)


class _Recorder:
    """The saved levels of a run. The box scheme's energies of a level are computed when the
    run's result is made, for every pending level at once (:meth:`_flush`): the same numbers
    as level by level (the sums run along each contiguous row either way), a tenth of the
    cost of about 0.1 ms a level, which a run that saves every step paid every step."""

    def __init__(self):
        self.t, self.z = [], []
        self.e = {k: [] for k in energy_mod.ENERGY_FIELDS}
        self._pending = []                    # (level, v, work or None, pressure or None)

    def add(self, t, z, v, work, stepper=None, pressure=None):
        """A saved level: its state, and its energy from the scheme's own velocity ``v``.

        A scheme whose discretisation has an energy of its own (``stepper.energies(work)``, e.g.
        RATTLE's chain) records that one; the others the box scheme's (:mod:`ringbuckle.model.energy`),
        later. ``work`` None: the work of a constant load, ``pressure`` times the level's area
        (:meth:`~ringbuckle.model.energy.LoadWork.deferred`).
        """
        own = getattr(stepper, "energies", None)
        if own is not None:
            self.add_saved(t, z, own(work if work is not None else pressure * energy_mod.polygon_area(z[0], z[1])))
            return
        self._pending.append((len(self.t), np.array(v), work, pressure))
        self.add_saved(t, z, {k: np.nan for k in self.e})

    def add_saved(self, t, z, energies):
        self.t.append(float(t))
        self.z.append(np.array(z))
        for k in self.e:
            self.e[k].append(float(energies[k]))

    #: levels per batch of :meth:`_flush`: the batch's copies stay small beside the frames
    #: (``integrate.checks``' memory estimate of a run holds)
    FLUSH_LEVELS = 512

    def _flush(self):
        """The energies of the pending levels, a batch at a time (:func:`~ringbuckle.model.energy.energies`)."""
        pending, self._pending = self._pending, []
        for b0 in range(0, len(pending), self.FLUSH_LEVELS):
            batch = pending[b0:b0 + self.FLUSH_LEVELS]
            Z = np.array([self.z[p[0]] for p in batch])
            V = np.array([p[1] for p in batch])
            area = energy_mod.polygon_area(Z[:, 0], Z[:, 1])
            kin = energy_mod.kinetic(V[:, 0], V[:, 1])
            ben = energy_mod.bending(Z[:, 3])
            for (i, _, w, pr), k, b, a in zip(batch, kin, ben, area):
                k, b, a = float(k), float(b), float(a)
                work = float(w) if w is not None else float(pr) * a
                self.e["kinetic"][i], self.e["bending"][i], self.e["area"][i] = k, b, a
                self.e["energy"][i] = k + b + work

    def result(self, ring, meta, state=None):
        self._flush()
        Z = np.array(self.z)                  # (T, 6, N)
        lam = DiscreteRing.tension(np.moveaxis(Z, 1, 0))
        return RunResult(t=np.array(self.t), s=ring.s.copy(), x=Z[:, 0], y=Z[:, 1], theta=Z[:, 2],
                         kappa=Z[:, 3], Fx=Z[:, 4], Fy=Z[:, 5], lam=lam, meta=meta, state=state or {},
                         **{k: np.array(v) for k, v in self.e.items()})


