"""The error of a run that failed, which every part of the engine raises."""
from __future__ import annotations

from pathlib import Path

from ..rundir import LOG


class RunError(RuntimeError):
    """A run that failed: carries LAMMPS's own message, the run directory and the parameters."""

    def __init__(self, run_dir: Path, message: str, params: dict | None = None, log: str = LOG):
        self.run_dir, self.lammps_message, self.params = Path(run_dir), message, params or {}
        shown = ", ".join(f"{k}={v}" for k, v in self.params.items())
        super().__init__(f"run {self.run_dir} failed: {message}\n  parameters: {shown}\n  see {self.run_dir / log}")
        self._log = log

    def __reduce__(self):  # crosses process pools whole
        return RunError, (self.run_dir, self.lammps_message, self.params, self._log)

