#!/usr/bin/env python3
"""The dry run with its log on: check_dryrun_log.py DRYRUN SIM WORKDIR [SECONDS]

Runs DRYRUN --duration SECONDS --log-csv WORKDIR/log.csv and checks that
  - the loop stopped in Damping with no heap call after the start,
  - the CSV has one row per tick the loop ran, and the drain wrote exactly those rows,
  - the ring dropped nothing,
  - the rows are 1 ms apart (one per firmware tick) and every row has every column,
  - the header is the simulator's: that of SIM --duration 0.05 --out WORKDIR/sim.
Prints the loop's and the drain's figures.
"""
import csv
import os
import re
import subprocess
import sys


def fail(msg):
    print(f"FAIL: {msg}")
    sys.exit(1)


def main():
    if len(sys.argv) not in (4, 5):
        print(__doc__)
        sys.exit(2)
    dryrun, sim, work = sys.argv[1:4]
    seconds = sys.argv[4] if len(sys.argv) == 5 else "3"
    os.makedirs(work, exist_ok=True)
    log = os.path.join(work, "log.csv")
    if os.path.exists(log):
        os.remove(log)
    p = subprocess.run([dryrun, "--duration", seconds, "--log-csv", log], capture_output=True, text=True,
                       timeout=300)
    out = p.stdout
    if p.returncode != 0:
        fail(f"dryrun exit {p.returncode}\n{out}\n{p.stderr}")
    m = re.search(r"loop: stopped after (\d+) ticks", out)
    if not m:
        fail(f"no loop line\n{out}")
    ticks = int(m.group(1))
    m = re.search(r"log: (\d+) rows to .*, dropped by the ring (\d+), lost to write errors (\d+)", out)
    if not m:
        fail(f"no log line\n{out}")
    written, dropped, lost = (int(g) for g in m.groups())
    if "mode: damping" not in out:
        fail(f"did not end in damping\n{out}")
    if "heap after start: 0 allocations" not in out:
        fail(f"heap calls after the start\n{out}")

    with open(log, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], rows[1:]
    if dropped != 0 or lost != 0:
        fail(f"the ring dropped {dropped} rows, {lost} lost to write errors")
    if len(data) != ticks or written != ticks:
        fail(f"{len(data)} rows in the file, {written} written by the drain, {ticks} ticks run")
    bad = [i for i, r in enumerate(data) if len(r) != len(header)]
    if bad:
        fail(f"{len(bad)} rows without {len(header)} columns, first at row {bad[0]}")
    t = [float(r[0]) for r in data]
    gaps = [i for i in range(1, len(t)) if abs(t[i] - t[i - 1] - 0.001) > 1e-6]
    if gaps:
        fail(f"rows not 1 ms apart at {len(gaps)} places, first after t = {t[gaps[0] - 1]}")

    simdir = os.path.join(work, "sim")
    q = subprocess.run([sim, "--duration", "0.05", "--out", simdir], capture_output=True, text=True, timeout=300)
    if q.returncode != 0:
        fail(f"sim exit {q.returncode}: {q.stderr}")
    with open(os.path.join(simdir, "log.csv"), newline="") as f:
        sim_header = next(csv.reader(f))
    if header != sim_header:
        fail(f"header differs from the simulator's:\n{header}\n{sim_header}")

    for line in out.splitlines():
        if line.startswith("loop:") or line.startswith("log:"):
            print(line)
    print(f"ok: {ticks} ticks, {len(data)} rows, {len(header)} columns as the simulator's, dropped 0")


if __name__ == "__main__":
    main()
