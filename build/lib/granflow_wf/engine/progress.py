"""The progress line of a run, read from the engine's log as it grows."""
from __future__ import annotations

import math
import sys
import threading
import time
from pathlib import Path


class Progress:
    """One line of progress for the whole run, from the engine's log as it grows: simulated time
    out of the total, the share done, steps/s and the time left. On a terminal the line is
    rewritten in place; elsewhere (a Snakemake log) a line is printed every ``every`` seconds."""

    def __init__(self, log: Path, p, first: int, every: float = 10.0):
        self.log, self.dt, self.total, self.first = log, p.dt, p.total_steps(), first
        self.tty, self.every = sys.stdout.isatty(), every
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._watch, daemon=True)

    def __enter__(self):
        self._start = time.perf_counter()
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        if self.tty:
            print(flush=True)

    def _last_step(self, offset: int) -> tuple[int | None, int]:
        """The newest step in the log's new lines (a thermo line starts with its step)."""
        try:
            with open(self.log, "rb") as f:
                f.seek(offset)
                chunk = f.read()
        except OSError:
            return None, offset
        step = None
        for line in chunk.splitlines():
            fields = line.split()
            if len(fields) >= 2 and fields[0].isdigit():
                try:
                    float(fields[1])
                except ValueError:
                    continue
                step = int(fields[0])
        return step, offset + len(chunk)

    def _watch(self) -> None:
        offset, step, shown = 0, self.first, time.perf_counter()
        while not self._stop.wait(0.5 if self.tty else 1.0):
            found, offset = self._last_step(offset)
            step = found if found is not None else step
            now = time.perf_counter()
            if self.tty or now - shown >= self.every:
                print(self.line(step, now - self._start), end="\r" if self.tty else "\n", flush=True)
                shown = now

    def line(self, step: int, elapsed: float) -> str:
        rate = (step - self.first) / elapsed if elapsed > 0 else 0.0
        left = (self.total - step) / rate if rate > 0 else math.inf
        eta = "?" if not math.isfinite(left) else time.strftime("%H:%M:%S", time.gmtime(left))
        return (f"t = {step * self.dt:.1f} of {self.total * self.dt:.1f} (d/g)^1/2 ({step / self.total:.0%}), "
                f"{rate:,.0f} steps/s, {eta} left")

