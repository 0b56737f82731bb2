"""Where the study's time goes: a per-rule breakdown from a Snakemake log, and the core use.

    .venv/bin/python benchmarks/study_breakdown.py [.snakemake/log/<the run>.snakemake.log]

Reads the log of a `snakemake -j2` run (the newest one by default). Each job's time runs from
the timestamp before its "rule X:" block to the one before "Finished jobid: N". The table gives,
for every rule, its jobs, their summed time and its share of the total; and the whole run's wall
time, and how many cores were busy on average (summed job time over wall time). Markdown.

With ``--results results/PROFILE`` it also writes ``--json`` (default ``benchmarks/study.json``)
from the study's own records: the log's wall time and jobs; for every rule with a Snakemake
``benchmark:`` file (``results/PROFILE/benchmarks/RULE/...``), its jobs, their summed wall time
and CPU time; and the engines' core-seconds (wall time × ranks) from each run's ``run.json``.
Snakemake samples a job's CPU time every 30 s after its first 15 s, so the CPU time of a long
job misses up to its last 30 s a process: a lower bound. ``run.json``'s core-seconds are the
cores the runs held (wall time × ranks): on a shared machine, more than their CPU time.
"""
from __future__ import annotations

import argparse
import csv
import json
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


def records(results: Path) -> dict:
    """Per rule, from its benchmark files: jobs, summed wall time and CPU time (seconds); and the
    engines' core-seconds from every run.json under ``results``."""
    rules: dict[str, dict] = {}
    for tsv in sorted((results / "benchmarks").glob("*/**/*.tsv")):
        rule = tsv.relative_to(results / "benchmarks").parts[0]
        row = list(csv.DictReader(tsv.open(), delimiter="\t"))[-1]
        r = rules.setdefault(rule, {"jobs": 0, "wall_s": 0.0, "cpu_s": 0.0})
        r["jobs"] += 1
        r["wall_s"] += float(row["s"])
        r["cpu_s"] += float(row["cpu_time"]) if row["cpu_time"] not in ("", "NA") else 0.0
    engine = 0.0
    for done in results.glob("**/run.json"):
        run = json.loads(done.read_text())
        engine += run.get("wall_seconds", 0.0) * run.get("ranks", 1)
    return {"rules": rules, "engine_core_s": engine}


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log", nargs="?", type=Path, help="a Snakemake log (the newest one by default)")
    ap.add_argument("--results", type=Path, help="the study's results/PROFILE, for its records")
    ap.add_argument("--json", type=Path, default=Path(__file__).with_name("study.json"))
    args = ap.parse_args(argv)
    log = args.log or sorted(Path(".snakemake/log").glob("*.snakemake.log"))[-1]
    times, wall = parse(log)
    print(f"{log}\n")
    print(table(times, wall))
    if args.results:
        rec = records(args.results)
        study = {"log": str(log), "wall_s": wall, "jobs": sum(len(v) for v in times.values()),
                 "cpu_s": sum(r["cpu_s"] for r in rec["rules"].values()), **rec}
        args.json.write_text(json.dumps(study, indent=1) + "\n")
        print(f"\n{args.json}: cpu_s {study['cpu_s']:.0f} (a lower bound), engines' core-seconds "
              f"{rec['engine_core_s']:.0f}, wall_s {wall:.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
