"""Shared helpers for the benchmarks: the machine line, medians, and markdown tables."""

from __future__ import annotations

import os
import platform
import statistics
import time
from typing import Any


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    mem = ""
    try:
        with open("/proc/meminfo") as f:
            kb = int(f.readline().split()[1])
            mem = f", {kb / 2**20:.1f} GiB memory"
    except (OSError, ValueError, IndexError):
        pass
    return f"{cpu}, {os.cpu_count()} cores{mem}, Python {platform.python_version()}"


def table(headers: list[str], rows: list[list[Any]]) -> str:
    def fmt(v: Any) -> str:
        if isinstance(v, float):
            return f"{v:.4g}"
        return str(v)

    out = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    out += ["| " + " | ".join(fmt(v) for v in r) + " |" for r in rows]
    return "\n".join(out)


# ----------------------------------------------------------------------------- harness helpers


def median(xs: list[float]) -> float:
    """Median of a non-empty list (``nan`` when empty)."""
    xs = [float(x) for x in xs]
    return float(statistics.median(xs)) if xs else float("nan")


def ratio(a: float, b: float) -> float:
    """``a / b`` (``nan`` when ``b`` is 0 or not finite)."""
    try:
        return float(a) / float(b) if b and b == b and abs(b) != float("inf") else float("nan")
    except (TypeError, ZeroDivisionError):
        return float("nan")


def fit_exponent(x: list[float], y: list[float]) -> float:
    """Growth exponent ``k`` of ``y ~ c x^k``: least squares of log y on log x."""
    import numpy as np

    lx, ly = np.log(np.asarray(x, float)), np.log(np.asarray(y, float))
    ok = np.isfinite(lx) & np.isfinite(ly)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(lx[ok], ly[ok], 1)[0])


class Section:
    """One part of docs/benchmarks.md: markdown text plus the targets it judged."""

    def __init__(self, name: str, title: str) -> None:
        self.name, self.title = name, title
        self.parts: list[str] = []
        self.targets: list[tuple[str, bool | None, str]] = []

    def add(self, text: str) -> None:
        self.parts.append(text)

    def target(self, what: str, met: bool | None, figure: str) -> None:
        """Record a target: met True/False, or None when it could not be measured."""
        self.targets.append((what, met, figure))

    def markdown(self) -> str:
        return f"## {self.title}\n\n" + "\n\n".join(self.parts) + "\n"


def rss_mb() -> float:
    """Resident set size of this process now, MiB (Linux /proc)."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError):
        return float("nan")


class RssSampler:
    """Samples this process's RSS every ``period`` seconds in a thread: (time, MiB) pairs."""

    def __init__(self, period: float = 0.005) -> None:
        import threading

        self.period = period
        self.samples: list[tuple[float, float]] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        while not self._stop.is_set():
            self.samples.append((time.perf_counter(), rss_mb()))
            self._stop.wait(self.period)

    def __enter__(self) -> RssSampler:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()
        self.samples.append((time.perf_counter(), rss_mb()))

    def peak(self, t0: float = float("-inf"), t1: float = float("inf")) -> float:
        xs = [m for t, m in self.samples if t0 <= t <= t1]
        if not xs:  # a stage shorter than the period: the last sample before it
            xs = [m for t, m in self.samples if t <= t0][-1:] or [m for _, m in self.samples]
        return max(xs) if xs else float("nan")


def fmt_s(x: float) -> str:
    """Seconds with a sensible number of digits."""
    if x != x:
        return "-"
    if x < 0.01:
        return f"{x * 1000:.2f} ms"
    if x < 1:
        return f"{x * 1000:.0f} ms"
    return f"{x:.2f} s"


def fmt_x(x: float) -> str:
    """A ratio, e.g. ``0.42x``."""
    return "-" if x != x else f"{x:.3g}x"


def mark(met: bool | None) -> str:
    return {True: "met", False: "NOT met", None: "not measured"}[met]
