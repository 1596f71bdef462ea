r"""The no-solver linear prediction of the mode-statistics ensemble (:mod:`.mode_statistics`).

Every number here is a function of the run specs and the config alone (the initial state of
each seed, `eq:Init_Conditions`, and the frames its run saves), never of a run file: the
pipeline computes it beside the simulations (rule ``tabulate_mode_prediction``,
:func:`prediction_json`) and ``tabulate_mode_statistics`` reads it (:func:`read_prediction`).
The evolution and the reading are :mod:`ringbuckle.analysis.predict`'s (`eq:Sigma`, or the
grid's rates :math:`\sigma_h`, :mod:`ringbuckle.model.dispersion`).
"""

from __future__ import annotations

import numpy as np

from ..theory import linear
from . import measure, predict

__all__ = ["BATCH", "spec_frames", "predict_seeds", "predict_runs", "predict_distribution", "prediction_json",
           "read_prediction"]

#: seeds evolved at once by the no-solver prediction (memory: BATCH x 128 frames x N doubles)
BATCH = 250


def spec_frames(spec):
    """The frame times a run of ``spec`` saves (:func:`~ringbuckle.analysis.measure.frame_times`)."""
    return measure.frame_times(spec["t_end"], spec["dt"], spec["save_every"])


def predict_seeds(pressure, nodes, eps, seeds, times, threshold, coeffs=None, grid=False):
    r"""(n, t_visible) arrays of the linear prediction of many seeds (batched).

    ``coeffs`` (S, N//2+1) may be given (:func:`predict.initial_modes` does not
    depend on P, so one set serves every pressure). ``grid``: grow the modes at the box
    scheme's rates :math:`\sigma_h(n, P; N)` (:mod:`ringbuckle.model.dispersion`) instead of
    `eq:Sigma`'s, the rates the simulation on N nodes actually has.
    """
    if coeffs is None:
        coeffs = np.array([predict.initial_modes(pressure, nodes, eps, s) for s in seeds])
    k = np.arange(coeffs.shape[1])
    if grid:
        from ..model import dispersion as discrete

        def growth(tt):
            return discrete.growth_from_rest_grid(k, tt, pressure, nodes)
    else:
        def growth(tt):
            return linear.growth_from_rest(k, tt, pressure)
    n, tv = [], []
    for b in range(0, coeffs.shape[0], BATCH):
        nb, tb = predict.first_visible(coeffs[b:b + BATCH], growth, times, threshold=threshold, nodes=nodes)
        n.append(nb)
        tv.append(tb)
    return np.concatenate(n), np.concatenate(tv)


def _thresholds(config):
    """(main threshold, every threshold) of the ensemble."""
    main_thr = config["mode_selection"]["visible_threshold"]
    return main_thr, sorted(set([main_thr, *config["mode_statistics"]["thresholds"]]))


def _is_main_grid(spec, config):
    """True for a run on the main N and noise amplitude (the threshold rows reread only these)."""
    return (int(spec["nodes"]) == int(config["resolution"]["nodes"])
            and float(spec["eps"]) == float(config["noise"]["eps"]))


def _initial_modes(P, N, eps, seed, noise_nodes=None, cache=None):
    """:func:`predict.initial_modes`, computed once per (N, eps, seed, noise_nodes) in ``cache``
    (a dict, or None): the initial shape does not depend on P (it only sets the t = 0 force), so
    the runs of every pressure and the ``prediction_seeds`` distribution share one set."""
    if cache is None:
        return predict.initial_modes(P, N, eps, seed, noise_nodes)
    key = (int(N), float(eps), int(seed), noise_nodes)
    if key not in cache:
        cache[key] = predict.initial_modes(P, N, eps, seed, noise_nodes)
    return cache[key]


def predict_runs(specs, config, cache=None) -> list:
    """``[(run id, threshold, n, t, n_grid, t_grid)]``: the linear prediction of every run's seed.

    A function of the run specs alone (the initial state and the frames the run saves,
    :func:`spec_frames`), so the pipeline computes it beside the simulations (rule
    ``tabulate_mode_prediction``). Batched over the runs that share P, N and frames: one
    evolution per batch and threshold instead of one per run.
    """
    main_thr, thresholds = _thresholds(config)
    batches = {}
    for rid, sp in specs:
        key = (sp["pressure"], int(sp["nodes"]), sp["eps"], sp.get("noise_nodes"), sp["dt"], sp["t_end"],
               sp["save_every"])
        batches.setdefault(key, []).append((rid, sp))
    out = []
    for (P, N, eps, noise_nodes, *_), group in batches.items():
        frames = spec_frames(group[0][1])
        # the initial state of the run itself: an N-sensitivity run's noise is resampled from noise_nodes
        coeffs = np.array([_initial_modes(P, N, eps, int(sp["seed"]), noise_nodes, cache) for _, sp in group])
        for thr in (thresholds if _is_main_grid(group[0][1], config) else [main_thr]):
            n_p, t_p = predict_seeds(P, N, eps, None, frames, thr, coeffs=coeffs)
            n_g, t_g = predict_seeds(P, N, eps, None, frames, thr, coeffs=coeffs, grid=True)
            out += [(rid, thr, int(a), float(b), int(ag), float(bg))
                    for (rid, _), a, b, ag, bg in zip(group, n_p, t_p, n_g, t_g)]
    return out


def predict_distribution(specs, config, cache=None) -> dict:
    """``{P: (n, n_grid)}``: the no-solver prediction of ``prediction_seeds`` seeds at each main pressure.

    On the frames of the main run of the highest seed at that P (the frames of
    mode_statistics_distribution.csv), with `eq:Sigma`'s rates and the grid's.
    """
    main_thr, _ = _thresholds(config)
    N, eps = int(config["resolution"]["nodes"]), float(config["noise"]["eps"])
    S = int(config["mode_statistics"]["prediction_seeds"])
    last = {}
    for _, sp in specs:
        if _is_main_grid(sp, config) and sp["seed"] >= last.get(sp["pressure"], sp)["seed"]:
            last[sp["pressure"]] = sp
    coeffs = np.array([_initial_modes(0.0, N, eps, s, None, cache) for s in range(S)])
    return {P: tuple(predict_seeds(P, N, eps, range(S), spec_frames(last[P]), main_thr, coeffs=coeffs,
                                   grid=grid)[0] for grid in (False, True))
            for P in sorted(last)}


def prediction_json(specs, config) -> str:
    """The text of the ``tabulate_mode_prediction`` rule's output: :func:`predict_runs` and
    :func:`predict_distribution` (JSON keeps every bit of a float: Python writes the shortest repr)."""
    import json

    cache = {}
    dist = predict_distribution(specs, config, cache)
    return json.dumps({"runs": predict_runs(specs, config, cache),
                       "distribution": [[P, a.tolist(), b.tolist()] for P, (a, b) in dist.items()]}) + "\n"


def read_prediction(text) -> tuple:
    """``(runs, distribution)`` as :func:`tabulate_mode_statistics` takes them, from :func:`prediction_json`'s text."""
    import json

    data = json.loads(text)
    runs = {(rid, thr): (n, t, ng, tg) for rid, thr, n, t, ng, tg in data["runs"]}
    return runs, {P: (np.array(a, dtype=int), np.array(b, dtype=int)) for P, a, b in data["distribution"]}
