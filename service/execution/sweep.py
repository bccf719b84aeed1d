"""Parameter sweeps (the paper's Figures 12-15): many seeded plans, one curve per value.

A sweep is a list of *variations*, each varying one solver parameter (or several jointly,
``w1=w2=w3``) over a list of values while every other parameter keeps the base request's
value, one variation at a time as in the paper. Every (variation, value, seed) is one run of
:func:`service.planning.plan_report` with the seed ``base_seed + seed_index`` (the same seeds
for every value: common random numbers), so the numbers do not depend on the number of
worker processes nor on the order in which runs finish.
"""

from __future__ import annotations

import csv
import math
import os
import re
import statistics
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from antpath.aco.errors import ACOError
from antpath.aco.params import PARAMETER_BY_NAME
from antpath.request import PlanRequest
from antpath.service.errors import UserError

if TYPE_CHECKING:  # the executor (Dask) and the planner are imported where they run
    from antpath.service.execution.executor import Executor

__all__ = [
    "PAPER_REQUEST",
    "PAPER_VALUES",
    "CSV_COLUMNS",
    "RunOutcome",
    "SweepResult",
    "SweepSpec",
    "Variation",
    "paper_spec",
    "parse_vary",
    "run_sweep",
    "runs_document",
    "summarise",
    "write_csv",
    "write_figures",
    "write_summary_csv",
]

INT_PARAMS = ("colonies", "ants")

#: Section 3: start point 1, end point 50, tau0 1000, 100 colonies of 40 ants, preset paper.
PAPER_REQUEST = PlanRequest(points=(1, 50), mode="manual", preset="paper", smooth=False,
                            seed=0, params={"tau0": 1000.0, "colonies": 100, "ants": 40})
#: Values of each of the paper's four experiments (the paper prints its curves but not the
#: values; w1 = 5 is named in the text). The same list for all four.
PAPER_VALUES = (0.25, 0.5, 0.75, 1.0, 2.0, 5.0)

CSV_COLUMNS = ("experiment", "value", "seed", "colony", "best_length", "best_so_far",
               "optimum", "final_length", "final_gap", "error")


@dataclass(frozen=True)
class Variation:
    """One experiment: ``names`` set together to each of ``values``."""

    names: tuple[str, ...]
    values: tuple[float, ...]

    @property
    def label(self) -> str:
        """``"w1"`` or, for a joint variation, ``"w1=w2=w3"``."""
        return "=".join(self.names)

    @property
    def slug(self) -> str:
        """File-name form of :attr:`label` (``"w1-w2-w3"``)."""
        return re.sub(r"[^A-Za-z0-9_]+", "-", self.label).strip("-")

    def params(self, value: float) -> dict[str, float]:
        """The overrides of one value."""
        return {n: (int(value) if n in INT_PARAMS else float(value)) for n in self.names}


def parse_vary(text: str) -> Variation:
    """Parse ``NAME=V1,V2,...`` or a joint ``NAME=NAME=...=V1,V2,...``."""
    parts = [p.strip() for p in text.split("=")]
    if len(parts) < 2 or not parts[-1]:
        raise UserError(f"{text!r} is not NAME=V1,V2,...", field="--vary")
    names = tuple(parts[:-1])
    for name in names:
        if name not in PARAMETER_BY_NAME:
            raise UserError(f"unknown parameter {name!r}; one of {', '.join(PARAMETER_BY_NAME)}",
                            field="--vary")
    if len(set(names)) != len(names):
        raise UserError(f"{text!r} names a parameter twice", field="--vary")
    try:
        values = tuple(float(v) for v in parts[-1].split(",") if v.strip())
    except ValueError:
        raise UserError(f"{parts[-1]!r} is not a list of numbers", field="--vary") from None
    if not values:
        raise UserError(f"{text!r} gives no values", field="--vary")
    for name in names:
        if name in INT_PARAMS and any(v != int(v) or v < 1 for v in values):
            raise UserError(f"{name} takes whole numbers >= 1", field="--vary")
    return Variation(names, values)


@dataclass(frozen=True)
class SweepSpec:
    """What to sweep: a base request (seeded), the variations and the number of seeds."""

    request: PlanRequest
    variations: tuple[Variation, ...]
    seeds: int = 5

    def __post_init__(self) -> None:
        if self.seeds < 1:
            raise UserError("need at least one seed", field="--seeds")
        if not self.variations:
            raise UserError("give at least one --vary NAME=V1,V2,...", field="--vary")
        labels = [v.label for v in self.variations]
        if len(set(labels)) != len(labels):
            raise UserError("the same parameter is varied twice", field="--vary")

    @property
    def base_seed(self) -> int:
        """The seed of the base request (0 when unset); run seeds count up from it."""
        return int(self.request.seed or 0)

    def tasks(self) -> list[tuple[int, int, float, int]]:
        """Every run as ``(variation index, value index, value, seed)``, in output order."""
        return [(vi, k, value, self.base_seed + s)
                for vi, var in enumerate(self.variations)
                for k, value in enumerate(var.values)
                for s in range(self.seeds)]

    def run_request(self, variation: int, value: float, seed: int) -> PlanRequest:
        """The base request with one variation's ``value`` and ``seed`` applied."""
        params = {**dict(self.request.params), **self.variations[variation].params(value)}
        return replace(self.request, params=params, seed=seed)


@dataclass(frozen=True)
class RunOutcome:
    """One run: the per-colony best total length (summed over the legs) and the end."""

    variation: int
    value: float
    seed: int
    history: tuple[float | None, ...]
    optimum: float | None
    final_length: float | None
    final_gap: float | None
    seconds: float
    error: str = ""
    length: float | None = None  # the (smoothed) path length; final_length is the grid's


@dataclass
class SweepResult:
    """All runs of a sweep, in :meth:`SweepSpec.tasks` order."""

    spec: SweepSpec
    runs: list[RunOutcome] = field(default_factory=list)


# ----------------------------------------------------------------------------- running


@dataclass(frozen=True)
class SweepRun:
    """One run of a sweep (a job for any executor); ``shared`` is ``(scene, grid)``."""

    spec: SweepSpec
    task: tuple[int, int, float, int]

    def run(self, site: Any, shared: tuple[Any, Any]) -> RunOutcome:
        from antpath.service.execution.planning import plan_report
        from antpath.service.execution.worker import scene_world

        scene, grid, world = scene_world(*shared)
        vi, _, value, seed = self.task
        request = self.spec.run_request(vi, value, seed)
        try:
            report = plan_report(scene, grid, request, world=world)
        except ACOError as exc:
            return RunOutcome(vi, value, seed, (), None, None, None, 0.0, error=str(exc))
        return _outcome(vi, value, seed, report)


def _outcome(vi: int, value: float, seed: int, report: Any) -> RunOutcome:
    legs = report.result.legs
    colonies = max((len(leg.history) for leg in legs), default=0)
    history: list[float | None] = []
    for c in range(colonies):
        # A leg without colonies (start = end) adds its length; a colony in which no ant
        # arrived (an infinite best) leaves the total undefined.
        parts = [float(leg.history[c]) if c < len(leg.history)
                 else (float(leg.grid_length) if not len(leg.history) else math.inf)
                 for leg in legs]
        total = sum(parts)
        history.append(total if math.isfinite(total) else None)
    optimum = float(sum(float(leg.optimum) for leg in legs))
    grid_length = float(report.result.grid_length)
    gap = grid_length / optimum - 1.0 if optimum > 0 else 0.0
    return RunOutcome(vi, value, seed, tuple(history), optimum, grid_length,
                      0.0 if abs(gap) < 1e-12 else gap, report.seconds,
                      length=float(report.result.length))


def run_sweep(spec: SweepSpec, scene: Any, grid: Any, *, workers: int | None = None,
              executor: Executor | None = None,
              on_done: Callable[[RunOutcome], None] | None = None) -> SweepResult:
    """Run every task of ``spec`` on ``scene``/``grid``.

    On ``executor`` (a Dask cluster, say) when given, else over ``workers`` local processes
    (``workers=1`` runs in this process). The scene and grid travel once per worker. The
    result lists the runs in task order whatever the executor and the worker count;
    ``on_done`` is called as each run finishes (progress bars). A run whose worker kept
    dying (see :func:`service.executor.map_tasks`) is a failed run with that error.
    """
    from antpath.service.execution.executor import LocalExecutor, Lost, map_tasks

    tasks = spec.tasks()
    outcomes: list[RunOutcome | None] = [None] * len(tasks)
    workers = max(1, min(workers or os.cpu_count() or 1, len(tasks)))
    if executor is None and workers == 1:
        for i, task in enumerate(tasks):
            outcomes[i] = SweepRun(spec, task).run(None, (scene, grid))
            if on_done is not None:
                on_done(outcomes[i])  # type: ignore[arg-type]
        return SweepResult(spec, [o for o in outcomes if o is not None])
    ex = executor if executor is not None else LocalExecutor(workers)
    try:
        shared = ex.share(scene.content_hash, (scene, grid))
        for i, out in map_tasks(ex, [(shared, SweepRun(spec, t)) for t in tasks]):
            if isinstance(out, Lost):
                vi, _, value, seed = tasks[i]
                out = RunOutcome(vi, value, seed, (), None, None, None, 0.0,
                                 error=f"worker died {out.attempts} times: {out.detail}")
            outcomes[i] = out
            if on_done is not None:
                on_done(out)
    finally:
        if executor is None:
            ex.close()
    return SweepResult(spec, [o for o in outcomes if o is not None])


def runs_document(result: SweepResult) -> dict[str, Any]:
    """``sweep --json``: one entry per run, in task order (varied values, seed, lengths)."""
    runs = []
    for run in result.runs:
        var = result.spec.variations[run.variation]
        runs.append({"experiment": var.label, **var.params(run.value), "seed": run.seed,
                     "length": run.length, "grid_length": run.final_length,
                     "gap": run.final_gap, "seconds": run.seconds, "error": run.error or None})
    return {"runs": runs}


def paper_spec(*, seeds: int = 5, seed: int = 0,
               values: Sequence[float] = PAPER_VALUES) -> SweepSpec:
    """The paper's four experiments (Figures 12-15) on its 75-point space."""
    vals = tuple(float(v) for v in values)
    return SweepSpec(replace(PAPER_REQUEST, seed=seed),
                     (Variation(("w3",), vals), Variation(("w2",), vals),
                      Variation(("w1",), vals), Variation(("w1", "w2", "w3"), vals)),
                     seeds)


# ----------------------------------------------------------------------------- output


def _num(x: float | None) -> str:
    return "" if x is None or not math.isfinite(x) else repr(float(x))


def _best_so_far(history: Iterable[float | None]) -> list[float | None]:
    out: list[float | None] = []
    best = math.inf
    for h in history:
        if h is not None:
            best = min(best, h)
        out.append(best if math.isfinite(best) else None)
    return out


def write_csv(result: SweepResult, path: Path) -> Path:
    """One row per (run, colony): :data:`CSV_COLUMNS`; a failed run has one row, colony 0."""
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(CSV_COLUMNS)
        for run in result.runs:
            label = result.spec.variations[run.variation].label
            common = [label, repr(run.value), run.seed]
            tail = [_num(run.optimum), _num(run.final_length), _num(run.final_gap), run.error]
            if not run.history:
                w.writerow(common + [0, "", ""] + tail)
                continue
            for c, (h, b) in enumerate(zip(run.history, _best_so_far(run.history),
                                           strict=True)):
                w.writerow(common + [c + 1, _num(h), _num(b)] + tail)
    return path


@dataclass(frozen=True)
class ValueSummary:
    """How the seeds of one value fared."""

    experiment: str
    value: float
    runs: int
    failed: int
    reached_optimum: int
    mean_final_gap: float | None
    worst_final_gap: float | None
    median_first_optimal_colony: float | None
    median_first_colony_gap: float | None
    median_seconds: float


def _first_optimal(run: RunOutcome) -> int | None:
    if run.optimum is None:
        return None
    for c, h in enumerate(run.history):
        if h is not None and h <= run.optimum * (1 + 1e-9):
            return c + 1
    return None


def _median(xs: Sequence[float]) -> float | None:
    return float(statistics.median(xs)) if xs else None


def _mean(xs: Sequence[float]) -> float | None:
    return float(statistics.fmean(xs)) if xs else None


def summarise(result: SweepResult) -> list[ValueSummary]:
    """One :class:`ValueSummary` per (variation, value), in spec order."""
    out = []
    for vi, var in enumerate(result.spec.variations):
        for value in var.values:
            runs = [r for r in result.runs if r.variation == vi and r.value == value]
            ok = [r for r in runs if not r.error]
            firsts = [f for f in (_first_optimal(r) for r in ok) if f is not None]
            final_gaps = [r.final_gap for r in ok if r.final_gap is not None]
            gaps0 = [r.history[0] / r.optimum - 1 for r in ok
                     if r.history and r.history[0] is not None and r.optimum]
            out.append(ValueSummary(
                var.label, value, len(runs), len(runs) - len(ok), len(firsts),
                _mean(final_gaps), max(final_gaps) if final_gaps else None,
                _median([float(f) for f in firsts]), _median(gaps0),
                _median([r.seconds for r in runs]) or 0.0))
    return out


def write_summary_csv(summary: Sequence[ValueSummary], path: Path) -> Path:
    """The per-value summary (seconds left out: it is the only non-reproducible number)."""
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["experiment", "value", "runs", "failed", "reached_optimum",
                    "mean_final_gap", "worst_final_gap", "median_first_optimal_colony",
                    "median_first_colony_gap"])
        for s in summary:
            w.writerow([s.experiment, repr(s.value), s.runs, s.failed, s.reached_optimum,
                        _num(s.mean_final_gap), _num(s.worst_final_gap),
                        _num(s.median_first_optimal_colony),
                        _num(s.median_first_colony_gap)])
    return path


def _quantiles(columns: list[list[float | None]]) -> tuple[list[float], list[float],
                                                           list[float]]:
    med, low, high = [], [], []
    for col in columns:
        xs = sorted(x for x in col if x is not None)
        if not xs:
            med.append(math.nan)
            low.append(math.nan)
            high.append(math.nan)
            continue
        med.append(float(statistics.median(xs)))
        if len(xs) >= 2:
            q = statistics.quantiles(xs, n=4, method="inclusive")
            low.append(q[0])
            high.append(q[2])
        else:
            low.append(xs[0])
            high.append(xs[0])
    return med, low, high


def write_figures(result: SweepResult, out_dir: Path, *, title: str = "") -> list[Path]:
    """One convergence figure per variation: ``sweep-{slug}.png``."""
    from antpath.service.artifacts import plots

    files = []
    for vi, var in enumerate(result.spec.variations):
        curves: dict[str, list[float]] = {}
        bands: dict[str, tuple[list[float], list[float]]] = {}
        optimum = None
        for value in var.values:
            runs = [r for r in result.runs if r.variation == vi and r.value == value
                    and not r.error]
            label = f"{var.label} = {value:g}"
            failed = sum(1 for r in result.runs if r.variation == vi and r.value == value
                         and r.error)
            if failed:
                label += f" ({failed} failed)"
            if not runs:
                curves[label] = []
                continue
            optimum = runs[0].optimum if optimum is None else optimum
            reached = sum(1 for r in runs if _first_optimal(r) is not None)
            label += f"  ({reached}/{len(runs)} optimal)"
            n = max(len(r.history) for r in runs)
            columns = [[r.history[c] if c < len(r.history) else None for r in runs]
                       for c in range(n)]
            med, low, high = _quantiles(columns)
            curves[label] = med
            bands[label] = (low, high)
        base = ", ".join(f"{k}={v:g}" for k, v in sorted(result.spec.request.params.items())
                         if k not in var.names)
        heading = title or f"varying {var.label}"
        heading += f"\n{result.spec.seeds} seeds, median and quartiles"
        if base:
            heading += f"; {base}"
        files.append(plots.plot_convergence(curves, out_dir / f"sweep-{var.slug}.png",
                                            optimum=optimum, title=heading, bands=bands))
    return files
