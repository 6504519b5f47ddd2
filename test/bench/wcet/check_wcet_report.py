#!/usr/bin/env python3
"""Runs `wcet_report --quick --out DIR` and checks that the report's numbers are consistent.

usage: check_wcet_report.py [--emulator CMD] [--cycles N] [--ftz-compare] WCET_REPORT DIR

--emulator runs the tool through CMD (e.g. "qemu-aarch64;-L;/usr/aarch64-linux-gnu", CMake's
list form, for the cross build); the report must then say its timings are emulated, and, since
that emulator is there (the tool gets it in LOCOPUSH_WCET_QEMU for its qemu trace count), it must
give every task's instruction count. --ftz-compare asks the tool for its pass without
flush-to-zero, whose table is then checked too.

The checks are of structure and arithmetic, never of timing: the schedule's rows and slices as
schedule.hpp states them, the JSON contract of issue 13 (frames[], tasks[], solvers[],
late_fast_tasks), the sums per frame, the solver bounds, the cap path at the cap, the
instruction counts per frame and per solve, the robot-computer arithmetic, the stack figures.
"""
import json
import math
import os
import re
import subprocess
import sys

TASK_CONTRACT = ["name", "samples", "min_us", "median_us", "p99_us", "p999_us", "max_us", "pwcet_us"]
FRAME_CONTRACT = ["frame_us", "sum_max_us", "sum_bound_us", "max_tick_us"]
SOLVER_CONTRACT = ["stage", "cap", "cap_path_iterations", "cap_path_instructions", "bound_us"]
# What the libraries' call graphs cannot see below a task (libm, libc) may add to the paint.
EXTERNAL_STACK_ALLOWANCE = 1024

failures = []
PASSES = 3  # the tool's default number of timed passes


def check(cond, what):
    if not cond:
        failures.append(what)
    return cond


def close(a, b, tol=2e-3, abs_tol=1e-3):
    return abs(a - b) <= max(abs_tol, tol * max(abs(a), abs(b)))


def schedule_rows():
    """The schedule's task names in table order, from firmware/loop/schedule.hpp."""
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "..", "..", "..", "firmware", "loop", "schedule.hpp")) as f:
        src = f.read()
    table = src[src.index("kSchedule = {{"):]
    table = table[:table.index("}};")]
    return re.findall(r'\{TaskId::\w+,\s*"(\w+)"', table)


def main():
    args = sys.argv[1:]
    emulator, extra = [], []
    while args and args[0].startswith("--"):
        if args[0] == "--emulator" and len(args) > 1:
            emulator = [a for a in args[1].replace(";", " ").split() if a]
            args = args[2:]
        elif args[0] == "--cycles" and len(args) > 1:
            extra += ["--cycles", args[1]]
            args = args[2:]
        elif args[0] == "--ftz-compare":
            extra += ["--ftz-compare"]
            args = args[1:]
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
    print(proc.stdout)
    for f in ("wcet-report.md", "wcet-report.json"):
        check(os.path.isfile(os.path.join(out, f)), "missing " + f)
    with open(os.path.join(out, "wcet-report.json")) as f:
        r = json.load(f)

    for key in ("platform", "method", "tasks", "frames", "solvers", "late_fast_tasks", "static_memory_bytes",
                "schedule", "targets", "robot_computer", "ftz", "stack", "lateness"):
        check(key in r, "top-level key %s missing" % key)
    if emulator:
        check(r.get("timings_emulated") is True, "run under an emulator, timings not labelled emulated")

    # ---- tasks: the schedule's rows, in its order ----
    rows = schedule_rows()
    check(len(rows) >= 2, "could not read the schedule's rows from schedule.hpp")
    names = [t["name"] for t in r["tasks"]]
    check(names == rows, "tasks %s != the schedule's rows %s" % (names, rows))
    tasks = {t["name"]: t for t in r["tasks"]}
    cycles = r["cycles"]
    sched = r["schedule"]
    hyper = sched["hyperperiod_ticks"]
    period = sched["mpc_period_ticks"]
    slices = sched["stage2_slice_iterations"]
    check(len(slices) == period, "stage 2 slices: %d, the MPC period %d" % (len(slices), period))

    def budget(task, frame):
        if task["name"] == "stage2_mpc":
            return (sched["stage2_setup_us"] if frame % period == 0 else 0) + \
                slices[frame % period] * sched["stage2_iteration_us"]
        return task["budget_us"]

    def runs_in(task, frame):
        return frame % task["period_ticks"] == task["phase_ticks"]

    for name, t in tasks.items():
        for k in TASK_CONTRACT:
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
        c = t["clean"]
        fl = t["repeat_floor"]
        # The floor holds every run undisturbed in some pass, each at most its first-pass time.
        check(c["samples"] <= fl["samples"] <= t["samples"] and fl["min_us"] <= c["min_us"] + 1e-9 and
              fl["pwcet_us"] >= fl["max_us"], name + ": repeat floor inconsistent with the first pass")
        check(c["samples"] <= t["samples"] and c["max_us"] <= t["max_us"] + 1e-9 and c["pwcet_us"] >= c["max_us"],
              name + ": the undisturbed figures are not a subset of the run's")
        # Per frame: the task's runs split by frame, with the frame's budget.
        frames = {f["frame"]: f for f in t["frames"]}
        check(sorted(frames) == [f for f in range(hyper) if runs_in(t, f)], name + ": per-frame entries")
        check(sum(f["samples"] for f in frames.values()) == t["samples"], name + ": per-frame samples do not add up")
        check(close(max(f["max_us"] for f in frames.values()), t["max_us"]), name + ": per-frame maxima")
        over = 0
        for fi, f in frames.items():
            check(f["budget_us"] == budget(t, fi), "%s frame %d: budget %s, schedule %s" %
                  (name, fi, f["budget_us"], budget(t, fi)))
            check(0 <= f["overruns"] <= f["samples"], "%s frame %d: overruns out of range" % (name, fi))
            if f["max_us"] < f["budget_us"] + 0.5:
                check(f["overruns"] == 0, "%s frame %d: overruns counted, yet max within the budget" % (name, fi))
            if f["overruns"] == 0:
                check(f["max_us"] < f["budget_us"] + 0.5, "%s frame %d: max above budget, no overrun" % (name, fi))
            over += f["overruns"]
        check(over == t["overruns"], name + ": per-frame overruns do not add up")
        e = t["evt"]
        check(e["blocks"] * e["block_size"] <= t["samples"], name + ": more block samples than runs")
        # Stack: the measured paint never reached its end; with GCC's call graphs, the static bound
        # of the entry covers it (plus what the graphs cannot see: libm, libc).
        check(t["stack_bytes"] is not None and t["stack_bytes"] > 0, name + ": no measured stack")
        check(not t["stack_saturated"], name + ": the stack paint was used up (raise kPaintBytes)")
        if r["stack"]["complete"] and t["stack_bytes"]:
            b = t["stack_bound_bytes"]
            check(b is not None and b > 0, name + ": no static stack bound")
            if b:
                check(t["stack_bytes"] <= b + EXTERNAL_STACK_ALLOWANCE,
                      "%s: measured stack %d B above the static bound %d B + %d" %
                      (name, t["stack_bytes"], b, EXTERNAL_STACK_ALLOWANCE))
        check(0 <= t["underflow_runs"] <= t["instrumented_runs"], name + ": underflow runs out of range")
        check(t["instructions"] is None or t["instructions"] > 0, name + ": instructions not positive")
        if r.get("instructions_method") is not None:  # a counter ran: every task has its counts per frame
            check(t["instructions"] is not None and t["instructions"] > 0,
                  "%s: no instruction count, yet %s ran" % (name, r["instructions_method"]))
            per = t["instructions_per_frame"]
            check(len(per) == hyper, name + ": instructions_per_frame length")
            for fi in range(hyper):
                if runs_in(t, fi):
                    check(per[fi] is not None and per[fi] > 0, "%s: no count in frame %d" % (name, fi))
            check(close(max(p for p in per if p is not None), t["instructions"]), name + ": instructions != max of frames")
    fast = [t for t in tasks.values() if t["period_ticks"] == 1 and t["name"] != "stage2_mpc"]
    if r["stack"]["call_graph_files"] > 0 and not r["stack"]["complete"]:
        # Not a failure of the report: a compiler cache left objects without their call graph.
        print("note: %d objects without a call graph (a compiler cache?): the static stack bound is not checked"
              % r["stack"]["objects_without_call_graph"])

    # ---- solvers: the cap path runs every capped iteration; the bound's arithmetic ----
    solvers = {s["stage"]: s for s in r["solvers"]}
    check(sorted(solvers) == [1, 2], "solvers: %s" % sorted(solvers))
    for st, s in solvers.items():
        for k in SOLVER_CONTRACT:
            check(k in s, "solver %d: key %s missing" % (st, k))
        check(s["forced_solves"] > 0, "stage %d: no cap-path solve in the run" % st)
        check(s["cap_path_iterations"] == s["cap"], "stage %d: the cap path ran %s iterations, the cap is %d" %
              (st, s["cap_path_iterations"], s["cap"]))
        check(s["forced_at_cap"] == s["forced_solves"], "stage %d: %d of %d cap-path solves at the cap" %
              (st, s["forced_at_cap"], s["forced_solves"]))
        check(s["problems"] > 0 and s["worst_iteration_us"] is not None and s["worst_iteration_us"] > 0,
              "stage %d: no iteration measured" % st)
        check(s["early_stops"] == 0, "stage %d: %d re-solves stopped before the cap on the cap path" %
              (st, s["early_stops"]))
        if check(s["bound_us"] is not None and s["setup_us"] is not None, "stage %d: no bound" % st):
            check(close(s["bound_us"], s["setup_us"] + s["finish_us"] + s["cap"] * s["worst_iteration_us"]),
                  "stage %d: bound != set-up + end + cap x worst iteration" % st)
        check(s["iteration_within_schedule"] == (s["worst_iteration_us"] <= s["schedule_iteration_us"]),
              "stage %d: iteration_within_schedule disagrees with the figures" % st)
        check(s["schedule_iteration_us"] == sched["stage%d_iteration_us" % st] and
              s["schedule_setup_us"] == sched["stage%d_setup_us" % st], "stage %d: schedule constants" % st)
        per_problem = s["iteration_us_per_problem"]
        check(len(per_problem) > 0 and close(max(per_problem), s["worst_iteration_us"]),
              "stage %d: worst iteration != the worst problem's" % st)
        if r.get("instructions_method") is not None:
            check(s["cap_path_instructions"] is not None and s["cap_path_instructions"] > 0,
                  "stage %d: no cap-path instruction count" % st)
            check(s["iteration_instructions"] is not None and s["iteration_instructions"] > 0,
                  "stage %d: no instruction count of an iteration" % st)
    check(sum(slices) >= solvers[2]["cap"], "stage 2's slices %s do not reach its cap %d" % (slices, solvers[2]["cap"]))
    if r.get("instructions_method") is not None:
        t1, t2 = tasks["stage1_mpc"], tasks["stage2_mpc"]
        check(close(solvers[1]["cap_path_instructions"], t1["instructions"]), "stage 1: cap path != its run's count")
        per2 = t2["instructions_per_frame"]
        check(max(per2) <= solvers[2]["cap_path_instructions"] <= sum(per2) * (1 + 1e-9),
              "stage 2: the cap path's count is not one period's three slices")
        # Stage 2's cap path is at least its cap's iterations of the counted iteration.
        check(solvers[2]["cap_path_instructions"] >= solvers[2]["cap"] * solvers[2]["iteration_instructions"] * 0.999,
              "stage 2: cap-path instructions below cap x one iteration")

    # ---- frames: sums of the frame's own task figures, bounds from the solvers ----
    check(len(r["frames"]) == hyper, "frames: %d, hyperperiod %d" % (len(r["frames"]), hyper))
    for fr in r["frames"]:
        for k in FRAME_CONTRACT:
            check(k in fr, "frame: key %s missing" % k)
        i = fr["index"]
        check(fr["frame_us"] == sched["tick_us"], "frame %d: frame %s us, not the tick" % (i, fr["frame_us"]))
        members = [t for t in tasks.values() if runs_in(t, i)]
        check([t["name"] for t in fr["tasks"]] == [t["name"] for t in members], "frame %d: its tasks" % i)
        check(fr["budget_us"] == sum(budget(t, i) for t in members) and fr["budget_us"] <= sched["frame_limit_us"],
              "frame %d: budget %s (limit %s)" % (i, fr["budget_us"], sched["frame_limit_us"]))
        for ft in fr["tasks"]:
            t = tasks[ft["name"]]
            mine = [f for f in t["frames"] if f["frame"] == i][0]
            check(close(ft["max_us"], mine["max_us"]), "frame %d: %s max != its per-frame max" % (i, ft["name"]))
            check(close(ft["bound_us"], mine["bound_us"]), "frame %d: %s bound" % (i, ft["name"]))
            if t in fast:
                check(close(ft["bound_us"], t["repeat_floor"]["pwcet_us"]),
                      "frame %d: %s bound != the pWCET of its repeat floor" % (i, t["name"]))
            if ft["name"] == "stage1_mpc":
                check(close(ft["bound_us"], solvers[1]["bound_us"]), "frame %d: stage 1 bound != solver bound" % i)
        check(close(fr["sum_max_us"], sum(t["max_us"] for t in fr["tasks"])), "frame %d: sum of maxima" % i)
        check(close(fr["sum_bound_us"], sum(t["bound_us"] for t in fr["tasks"])), "frame %d: sum of bounds" % i)
        one_pass = sum(tasks[t["name"]]["clean"]["pwcet_us"] if tasks[t["name"]] in fast else t["bound_us"]
                       for t in fr["tasks"])
        check(close(fr["sum_bound_one_pass_us"], one_pass), "frame %d: sum of bounds at the first pass's pWCETs" % i)
        check(close(fr["solver_bound_us"], sum(t["bound_us"] for t in fr["tasks"]
                                               if t["name"] in ("stage1_mpc", "stage2_mpc"))),
              "frame %d: the solver rows' bounds" % i)
        check(fr["max_tick_us"] <= fr["sum_max_us"] * (1 + 1e-6) + 1e-3,
              "frame %d: one tick took longer than the sum of its tasks' maxima" % i)
        check(fr["max_tick_clean_us"] <= fr["max_tick_us"] + 1e-9, "frame %d: undisturbed tick above the largest" % i)
        if r.get("instructions_method") is not None:
            check(fr["instructions"] is not None and
                  close(fr["instructions"], sum(t["instructions"] for t in fr["tasks"])),
                  "frame %d: instructions != the sum of its tasks'" % i)
    # Stage 2's slices: iterations x the worst iteration, the set-up first, the end last.
    s2 = solvers[2]
    slice_bounds = [f["bound_us"] for f in sorted(tasks["stage2_mpc"]["frames"], key=lambda f: f["frame"])]
    for f, b in enumerate(slice_bounds):
        want = slices[f % period] * s2["worst_iteration_us"] + (s2["setup_us"] if f % period == 0 else 0) + \
            (s2["finish_us"] if f % period == period - 1 else 0)
        check(close(b, want), "stage 2 frame %d: slice bound %.3f != %.3f" % (f, b, want))
    check(close(sum(slice_bounds), s2["bound_us"] * hyper / period), "stage 2: slices do not add up to its bound")

    # ---- lateness and targets ----
    late = r["lateness"]
    check(late["fast_rows_per_frame"] == len(fast), "fast rows per frame")
    check(r["late_fast_tasks"] == late["late_by_solver_frames"] * len(fast), "late_fast_tasks != late frames x rows")
    check(late["late_by_solver_frames"] <= late["late_frames"], "late frames by solver above all late frames")
    tg = r["targets"]
    check(close(tg["worst_frame_bound_us"], max(f["sum_bound_us"] for f in r["frames"])), "targets: worst bound")
    check(close(tg["max_tick_us"], max(f["max_tick_us"] for f in r["frames"])), "targets: largest tick")
    check(close(tg["worst_frame_bound_one_pass_us"], max(f["sum_bound_one_pass_us"] for f in r["frames"])),
          "targets: worst bound at the first pass's pWCETs")

    # ---- the timed passes: the first is the run the figures are of ----
    passes = r["passes"]
    check(len(passes) == PASSES, "passes: %d, asked for %d" % (len(passes), PASSES))
    check([p["pass"] for p in passes] == list(range(1, len(passes) + 1)), "passes out of order")
    if passes:
        check(close(passes[0]["max_tick_us"], tg["max_tick_us"]), "pass 1's largest tick is not the report's")
        check(passes[0]["late_fast_tasks"] == r["late_fast_tasks"], "pass 1's late_fast_tasks is not the report's")
        check(passes[0]["disturbed_ticks"] == r["disturbed_ticks"]["any"], "pass 1's disturbed ticks")
        for p in passes:
            check(p["max_tick_clean_us"] <= p["max_tick_us"] + 1e-9, "pass %d: undisturbed tick above the largest" % p["pass"])
            check(len(p["max_tick_clean_in_other_passes_us"]) == len(passes) - 1,
                  "pass %d: its largest tick in the other passes" % p["pass"])
        # The ticks' floor: each of its ticks is one pass's undisturbed tick.
        ft = r["repeat_floor_ticks"]
        check(ft["ticks"] + ft["disturbed_in_every_pass"] == cycles, "floor ticks: count")
        check(ft["max_tick_us"] <= max(p["max_tick_clean_us"] for p in passes) + 1e-9, "floor ticks: largest tick")
        check(ft["late_by_solver_frames"] <= ft["late_frames"], "floor ticks: late frames by solver")
        check(ft["late_fast_tasks"] == ft["late_by_solver_frames"] * len(fast), "floor ticks: late_fast_tasks")
    check(tg["worst_frame_bound_ok"] == (tg["worst_frame_bound_us"] <= tg["limit_us"]), "targets: bound verdict")

    # ---- instructions ----
    if emulator:
        check(r.get("instructions_method") == "qemu-trace",
              "emulated run without the qemu trace count: %s" % r.get("instructions_note"))
    if r.get("instructions_window_total") is not None:
        counted = sum(t["instructions"] or 0 for t in tasks.values())
        check(counted <= r["instructions_window_total"],
              "the tasks' largest runs (%d instructions) exceed the window's total %d" %
              (counted, r["instructions_window_total"]))
    rc = r["robot_computer"]
    if r.get("instructions_method") is not None:
        check(rc["known"] is True, "robot computer: not known although instructions were counted")
        worst = max(f["instructions"] for f in r["frames"])
        check(close(rc["worst_frame_instructions"], worst, abs_tol=1.0), "robot computer: worst frame instructions")
        check(close(rc["worst_frame_us"], worst / rc["instructions_per_us"], abs_tol=0.1), "robot computer: time")
        check(close(rc["min_instructions_per_us_frame_limit"], worst / sched["frame_limit_us"], abs_tol=0.1),
              "robot computer: slowest machine for the frame limit")
        need = max(ft["instructions"] / ft["budget_us"] for f in r["frames"] for ft in f["tasks"])
        check(close(rc["min_instructions_per_us_budgets"], need, abs_tol=0.1), "robot computer: slowest machine")

    # ---- flush-to-zero ----
    cmp = r["ftz"]["comparison"]
    if "--ftz-compare" in extra:
        check(cmp is not None, "--ftz-compare gave no comparison")
        if cmp:
            rows_seen = {(c["name"], c["frame"]) for c in cmp}
            for name in names:
                check((name, None) in rows_seen, "ftz comparison: no row for " + name)
            for f in range(hyper):
                check(("stage2_mpc", f) in rows_seen, "ftz comparison: no row for stage 2 in frame %d" % f)
            for c in cmp:
                check(c["with_ftz"]["samples"] > 0 and c["without_ftz"]["samples"] > 0,
                      "ftz comparison %s: no samples" % c["name"])

    # ---- memory: the total covers the Firmware object and the libraries' data and bss ----
    m = r["static_memory"]
    check(r["static_memory_bytes"] == m["firmware_object_bytes"] + m["data_bytes"] + m["bss_bytes"],
          "static memory total")
    check(m["firmware_object_bytes"] > 0 and m["text_bytes"] > 0, "static memory figures missing")
    # The histograms exist (one per task).
    for name in names:
        check(os.path.isfile(os.path.join(out, "hist-%s.png" % name)), "no histogram for " + name)

    for f in failures:
        print("FAIL:", f)
    print("%d checks failed" % len(failures) if failures else "wcet report consistent")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
