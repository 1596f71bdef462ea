"""Measurements on a run's arrays, one definition each (pure functions; no tables, no solver).

* :mod:`.shape`: displacements, alpha_num (`eqn:AlphaNum`), length, radial deviation,
  mode spectrum, lobe count, first-visible time, mean radius;
* :mod:`.growth`: the cosh fit of a growth rate, the growth of one mode (and of the fastest) in a
  noise run, the growth of the area change;
* :mod:`.peaks`: the parabolic peak refinement, periodic peaks, crests (one definition, explicit sign);
* :mod:`.oscillation`: signed amplitude, the zero-crossing frequency, half-cycle peaks, damping,
  energy drift, orbit peaks;
* :mod:`.frames`: the frame times a run records.

Area and energy are :mod:`ringbuckle.model.energy`'s (``polygon_area``,
``regular_polygon_area``, ``kinetic``, ``bending``), re-exported here as ``polygon_area``
and ``regular_polygon_area`` so that a study needs one import.
"""

from ...model.energy import polygon_area, regular_polygon_area
from .frames import frame_times
from .growth import (AREA_ALPHA_MAX, FitError, area_growth_rate, fastest_mode_growth, growth_rate_fit,
                     mode_growth_rate)
from .oscillation import (amplitude_change, crossings, energy_drift, frequency, half_cycle_peaks, orbit,
                          refined_peaks, signed_amplitude)
from .peaks import (INWARD, OUTWARD, crest_count, crest_nodes, crest_positions, parabolic_vertex,
                    periodic_peaks)
from .shape import (VISIBLE_THRESHOLD, alpha_num, displacements, length, length_error, lobe_count,
                    mean_radius, mode_spectrum, radial_deviation, visible_time)

__all__ = ["polygon_area", "regular_polygon_area", "frame_times", "AREA_ALPHA_MAX", "FitError", "area_growth_rate",
           "fastest_mode_growth", "growth_rate_fit", "mode_growth_rate", "amplitude_change", "crossings", "energy_drift", "frequency", "half_cycle_peaks",
           "orbit", "refined_peaks", "signed_amplitude", "INWARD", "OUTWARD", "crest_count", "crest_nodes",
           "crest_positions", "parabolic_vertex", "periodic_peaks", "VISIBLE_THRESHOLD", "alpha_num",
           "displacements", "length", "length_error", "lobe_count", "mean_radius", "mode_spectrum",
           "radial_deviation", "visible_time"]
