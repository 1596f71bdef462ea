"""Where the pipeline writes, and what a build makes (figures and tables)."""

from __future__ import annotations

import os
from dataclasses import dataclass

@dataclass(frozen=True)
class Layout:
    """Where the pipeline writes, below one root (``.`` for paper, ``smoke`` for CI)."""

    root: str = "."

    def _p(self, *parts) -> str:
        return os.path.normpath(os.path.join(self.root, *parts))

    def run(self, rid: str) -> str:
        return self._p("runs", "simulate_ring", f"{rid}.npz")

    def result(self, name: str) -> str:
        return self._p("results", name)

    def figure(self, stem: str, ext: str) -> str:
        return self._p("figures", f"{stem}.{ext}")

    def log(self, rule: str, name: str | None = None) -> str:
        return self._p("logs", rule, f"{name}.log") if name else self._p("logs", f"{rule}.log")

    def benchmark(self, rule: str, name: str | None = None) -> str:
        """Snakemake's per-job timing (wall time, memory), summarised per rule in the README."""
        return (self._p("logs", "benchmarks", rule, f"{name}.tsv") if name
                else self._p("logs", "benchmarks", f"{rule}.tsv"))


FIGURES = ("fig01_schematic", "fig02_experiment", "fig03_zoology", "fig04_mode_selection",
           "fig05_amplitude_equation", "fig06_wna_shapes", "fig07_amplitude", "fig08_area",
           "fig09_lambda", "fig10_length_constraint")

TABLES = ("mode_selection.csv", "growth_rates.csv", "amplitude.csv", "area.csv", "lambda.csv",
          "length_error.csv", "claims.csv", "runs.csv", "amplitude_equation.csv",
          "shapes_experiment.csv", "shapes_zoology.csv", "shapes_wna.csv", "experiment.csv")


def table_key(name: str) -> str:
    """Python-safe key of a table file name (``lambda.csv`` -> ``lam``)."""
    stem = name.rsplit(".", 1)[0]
    return "lam" if stem == "lambda" else stem
