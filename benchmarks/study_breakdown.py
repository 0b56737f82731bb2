"""Where the study's time goes: a per-rule breakdown from a Snakemake log, and the core use.

    .venv/bin/python benchmarks/study_breakdown.py [.snakemake/log/<the run>.snakemake.log]

Reads the log of a `snakemake -j2` run (the newest one by default). Each job's time runs from
the timestamp before its "rule X:" block to the one before "Finished jobid: N". The table gives,
for every rule, its jobs, their summed time and its share of the total; and the whole run's wall
time, and how many cores were busy on average (summed job time over wall time). Markdown.
"""
from __future__ import annotations

import re
import sys
from collections import defaultdict
from datetime import datetime
from pathlib import Path

STAMP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]$")
START = re.compile(r"^(?:local)?rule (\w+):$")
JOBID = re.compile(r"^\s+jobid: (\d+)$")
DONE = re.compile(r"^Finished jobid: (\d+) \(Rule: (\w+)\)$")


def parse(log: Path) -> tuple[dict[str, list[float]], float]:
    """{rule: [seconds of each job]}, and the wall time from the first job to the last."""
    stamp = first = last = None
    started: dict[str, tuple[str, datetime]] = {}
    pending_rule = None
    times: dict[str, list[float]] = defaultdict(list)
    for line in log.read_text().splitlines():
        if m := STAMP.match(line):
            stamp = datetime.strptime(m.group(1), "%a %b %d %H:%M:%S %Y")
            first = first or stamp
            last = stamp
        elif m := START.match(line):
            pending_rule = (m.group(1), stamp)
        elif (m := JOBID.match(line)) and pending_rule:
            started[m.group(1)] = pending_rule
            pending_rule = None
        elif m := DONE.match(line):
            rule, t0 = started.pop(m.group(1), (m.group(2), stamp))
            times[rule].append((stamp - t0).total_seconds())
    return times, (last - first).total_seconds() if first else 0.0


def table(times: dict[str, list[float]], wall: float) -> str:
    total = sum(sum(v) for v in times.values())
    lines = ["| rule | jobs | job time (min) | share |", "|---|---|---|---|"]
    for rule, v in sorted(times.items(), key=lambda kv: -sum(kv[1])):
        lines.append(f"| {rule} | {len(v)} | {sum(v) / 60:.1f} | {sum(v) / total:.0%} |")
    lines.append(f"| all | {sum(len(v) for v in times.values())} | {total / 60:.1f} | |")
    lines += ["", f"wall time {wall / 60:.1f} min; job time / wall time = {total / wall:.2f} cores busy on average"]
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    logs = sorted(Path(".snakemake/log").glob("*.snakemake.log"))
    log = Path(argv[0]) if argv else logs[-1]
    times, wall = parse(log)
    print(f"{log}\n")
    print(table(times, wall))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
