#!/usr/bin/env python3
"""Runs `wcet_report --quick --out DIR` and checks that the report's numbers are consistent.

usage: check_wcet_report.py [--emulator CMD] [--cycles N] WCET_REPORT DIR

--emulator runs the tool through CMD (e.g. "qemu-aarch64;-L;/usr/aarch64-linux-gnu", CMake's
list form, for the cross build); the report must then say its timings are emulated, and, since
that emulator is there (the tool gets it in LOCOPUSH_WCET_QEMU for its qemu trace count), it must
give every task's instruction count.
"""
import json
import os
import subprocess
import sys

# The schedule table's task names (firmware/loop/schedule.hpp) and their frames.
SCHEDULED = ["read_inputs", "estimate", "stage1_mpc", "stage2_mpc", "leg_control",
             "write_motors", "safety", "log"]
TASK_KEYS = ["name", "budget_us", "samples", "min_us", "median_us", "p99_us", "p999_us", "max_us",
             "overruns", "pwcet_us", "stack_bytes", "instructions"]
FRAME_KEYS = ["index", "sum_max_us", "frame_us", "margin"]

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)


def close(a, b, tol=2e-3):
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def schedule_source():
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "..", "..", "..", "firmware", "loop", "schedule.hpp")) as f:
        return f.read()


def main():
    args = sys.argv[1:]
    emulator, extra = [], []
    while args and args[0].startswith("--"):
        if args[0] == "--emulator" and len(args) > 1:
            emulator = [a for a in args[1].replace(";", " ").split() if a]
            args = args[2:]
        elif args[0] == "--cycles" and len(args) > 1:
            extra = ["--cycles", args[1]]
            args = args[2:]
        else:
            break
    if len(args) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    tool, out = args
    env = dict(os.environ)
    if emulator:
        env["LOCOPUSH_WCET_QEMU"] = " ".join(emulator)
    proc = subprocess.run(emulator + [tool, "--quick", "--out", out] + extra, capture_output=True, text=True,
                          env=env)
    if proc.returncode != 0:
        print(proc.stdout, proc.stderr)
        print("wcet_report failed with", proc.returncode)
        return 1
    for f in ("wcet-report.md", "wcet-report.json"):
        check(os.path.isfile(os.path.join(out, f)), "missing " + f)
    with open(os.path.join(out, "wcet-report.json")) as f:
        r = json.load(f)

    for key in ("platform", "method", "tasks", "frames", "static_memory_bytes"):
        check(key in r, "top-level key %s missing" % key)
    if emulator:
        check(r.get("timings_emulated") is True, "run under an emulator, timings not labelled emulated")
    src = schedule_source()
    for name in SCHEDULED:
        check('"%s"' % name in src, "test's task list out of date: %s not in schedule.hpp" % name)
    tasks = {t["name"]: t for t in r["tasks"]}
    check(sorted(tasks) == sorted(SCHEDULED), "tasks %s != scheduled %s" % (sorted(tasks), sorted(SCHEDULED)))
    cycles = r["cycles"]
    for name, t in tasks.items():
        for k in TASK_KEYS:
            check(k in t, "%s: key %s missing" % (name, k))
        check(t["samples"] > 0, name + ": no samples")
        # Every episode restarts at tick 0: one rounding per episode.
        expected = cycles / t["period_ticks"]
        check(abs(t["samples"] - expected) <= r["episodes"], "%s: %d samples, %d ticks / period %d" %
              (name, t["samples"], cycles, t["period_ticks"]))
        order = [t["min_us"], t["median_us"], t["p99_us"], t["p999_us"], t["max_us"]]
        check(all(a <= b for a, b in zip(order, order[1:])), "%s: min <= median <= p99 <= p99.9 <= max fails: %s"
              % (name, order))
        check(t["min_us"] >= 0.0, name + ": a negative run time")
        check(t["pwcet_us"] >= t["max_us"], name + ": pWCET below the measured maximum")
        check(0 <= t["overruns"] <= t["samples"], name + ": overruns out of range")
        if t["max_us"] <= t["budget_us"]:
            check(t["overruns"] == 0, name + ": overruns counted, yet max within the budget")
        if t["overruns"] == 0:
            check(t["max_us"] < t["budget_us"] + 0.5, name + ": max above budget, no overrun counted")
        if r["stack"]["call_graph_files"] > 0:  # GCC's -fcallgraph-info (not with clang)
            check(t["stack_bytes"] is not None and t["stack_bytes"] > 0, name + ": no stack figure")
        check(t["instructions"] is None or t["instructions"] > 0, name + ": instructions not positive")
        if r.get("instructions_method") is not None:  # a counter ran: every task has its count
            check(t["instructions"] is not None and t["instructions"] > 0,
                  "%s: no instruction count, yet %s ran" % (name, r["instructions_method"]))
        e = t["evt"]
        check(e["blocks"] * e["block_size"] <= t["samples"], name + ": more block samples than runs")
    # Instructions: under the emulator the qemu trace counter must have run (the emulator is
    # there); the tasks' largest runs are distinct runs inside the counted window.
    if emulator:
        check(r.get("instructions_method") == "qemu-trace",
              "emulated run without the qemu trace count: %s" % r.get("instructions_note"))
    if r.get("instructions_window_total") is not None:
        counted = sum(t["instructions"] or 0 for t in tasks.values())
        check(counted <= r["instructions_window_total"],
              "the tasks' largest runs (%d instructions) exceed the window's total %d" %
              (counted, r["instructions_window_total"]))
    # Frames: the sums are the sums of the maxima of the tasks that run in them.
    hyper = max(t["period_ticks"] for t in tasks.values())
    check(len(r["frames"]) == hyper, "frames: %d, hyperperiod %d" % (len(r["frames"]), hyper))
    for fr in r["frames"]:
        for k in FRAME_KEYS:
            check(k in fr, "frame: key %s missing" % k)
        members = [t for t in tasks.values() if fr["index"] % t["period_ticks"] == t["phase_ticks"]]
        s = sum(t["max_us"] for t in members)
        check(close(fr["sum_max_us"], s), "frame %d: sum %.3f != %.3f" % (fr["index"], fr["sum_max_us"], s))
        check(fr["frame_us"] == 1000, "frame %d: frame %s us, not 1000" % (fr["index"], fr["frame_us"]))
        check(close(fr["margin"], fr["frame_us"] - fr["sum_max_us"]), "frame %d: margin" % fr["index"])
        check(fr["measured_max_us"] <= fr["sum_max_us"] * (1 + 1e-6) + 1e-3,
              "frame %d: one tick took longer than the sum of its tasks' maxima" % fr["index"])
    # Memory: the total covers the Firmware object and the libraries' data and bss.
    m = r["static_memory"]
    check(r["static_memory_bytes"] == m["firmware_object_bytes"] + m["data_bytes"] + m["bss_bytes"],
          "static memory total")
    check(m["firmware_object_bytes"] > 0 and m["text_bytes"] > 0, "static memory figures missing")
    # Solvers: the bound is cap x iteration + fixed, and the run hit the cap.
    for b in r["solver_bounds"]:
        check(b["problems"] > 0 and b["bound_us"] is not None and b["worst_iteration_us"] > 0,
              b["stage"] + ": no iteration measured")
        if b["bound_us"] is not None:
            check(close(b["bound_us"], b["fixed_us"] + b["iteration_cap"] * b["worst_iteration_us"]),
                  b["stage"] + ": bound != fixed + cap x iteration")
    check(r["solves"]["stage1_at_cap"] > 0 and r["solves"]["stage2_at_cap"] > 0, "no solve ran to its cap")
    for name, b in zip(("stage1_mpc", "stage2_mpc"), r["solver_bounds"]):
        check(tasks[name]["max_iterations_seen"] == b["iteration_cap"], name + ": the cap was never reached")
    # The histograms exist (one per task).
    for name in SCHEDULED:
        check(os.path.isfile(os.path.join(out, "hist-%s.png" % name)), "no histogram for " + name)

    for f in failures:
        print("FAIL:", f)
    print("%d checks failed" % len(failures) if failures else "wcet report consistent")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
