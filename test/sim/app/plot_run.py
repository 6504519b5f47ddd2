#!/usr/bin/env python3
"""Plots of one locopush_sim run: plot_run.py DIR

Reads DIR/log.csv and DIR/metrics.json (written by locopush_sim --out DIR) and writes into DIR:
  path.png     box path (truth) against the path and the firmware's reference, obstacles,
               box outlines once a second, the trunk's path
  heading.png  box heading against the reference heading
  contact.png  contact offset d and push force f_c: planned (firmware) and measured (plant)
  speed.png    box speed against the reference speed (the speed-step scenario's figure)
  solve.png    stage 1 and stage 2 solve times
Needs python3-matplotlib (Debian). Shaded: the time the firmware was in Push.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Polygon, Rectangle  # noqa: E402

NUMERIC_SKIP = {"mode", "fault", "stage1_status", "stage2_status"}


def load_log(path, every=1):
    cols = {}
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        for name in header:
            cols[name] = []
        for i, row in enumerate(reader):
            if i % every:
                continue
            for name, v in zip(header, row):
                if name in NUMERIC_SKIP:
                    cols[name].append(v)
                else:
                    cols[name].append(float(v) if v else math.nan)
    return cols


def push_spans(t, mode):
    spans, start = [], None
    for ti, m in zip(t, mode):
        if m == "push" and start is None:
            start = ti
        elif m != "push" and start is not None:
            spans.append((start, ti))
            start = None
    if start is not None:
        spans.append((start, t[-1]))
    return spans


def shade(ax, spans):
    for a, b in spans:
        ax.axvspan(a, b, color="0.92", zorder=0)


def box_outline(x, y, yaw, a, b):
    c, s = math.cos(yaw), math.sin(yaw)
    pts = []
    for u, v in ((-a / 2, -b / 2), (a / 2, -b / 2), (a / 2, b / 2), (-a / 2, b / 2)):
        pts.append((x + c * u - s * v, y + s * u + c * v))
    return pts


def draw_obstacles(ax, obstacles):
    for cx, cy, hx, hy in obstacles:
        ax.add_patch(Rectangle((cx - hx, cy - hy), 2 * hx, 2 * hy, color="0.45", alpha=0.6, zorder=1))


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    d = sys.argv[1]
    with open(os.path.join(d, "metrics.json")) as f:
        m = json.load(f)
    log = load_log(os.path.join(d, "log.csv"))
    t = log["t_s"]
    spans = push_spans(t, log["mode"])
    title = f"{m['scenario']}, {m['controller']}, mu {m['box']['mu']:g}"
    a, b = m["box"]["depth_m"], m["box"]["width_m"]
    path = m["path"]

    # Path.
    fig, ax = plt.subplots(figsize=(7, 6))
    draw_obstacles(ax, m.get("obstacles", []))
    ax.plot([p[0] for p in path], [p[1] for p in path], "k--", lw=1, label="path")
    ax.plot(log["ref_x"], log["ref_y"], color="tab:green", lw=1, alpha=0.7, label="reference (firmware)")
    ax.plot(log["true_box_x"], log["true_box_y"], color="tab:blue", lw=1.8, label="box")
    ax.plot(log["true_trunk_x"], log["true_trunk_y"], color="tab:orange", lw=0.8, alpha=0.7, label="trunk")
    for i in range(0, len(t), 1000):
        ax.add_patch(Polygon(box_outline(log["true_box_x"][i], log["true_box_y"][i], log["true_box_yaw"][i], a, b),
                             closed=True, fill=False, ec="tab:blue", lw=0.5, alpha=0.5))
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{title}: rms error {100 * m['rms_pos_err_m']:.1f} cm, success {m['success']}")
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "path.png"), dpi=110)
    plt.close(fig)

    # Heading.
    fig, ax = plt.subplots(figsize=(8, 3.5))
    shade(ax, spans)
    ax.plot(t, [math.degrees(v) for v in log["ref_yaw"]], "k--", lw=1, label="reference")
    ax.plot(t, [math.degrees(v) for v in log["true_box_yaw"]], color="tab:blue", label="box")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("heading [deg]")
    ax.set_title(f"{title}: rms heading error {m['rms_heading_err_deg']:.2f} deg")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "heading.png"), dpi=110)
    plt.close(fig)

    # Contact offset and force.
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    shade(ax1, spans)
    shade(ax2, spans)
    head_d = [v if act > 0.5 else math.nan for v, act in zip(log["head_d"], log["head_active"])]
    ax1.plot(t, log["d"], color="tab:red", lw=1, label="d planned")
    ax1.plot(t, head_d, color="tab:blue", lw=0.8, alpha=0.8, label="d measured (plant)")
    ax1.axhline(b / 2, color="0.5", lw=0.8, ls=":")
    ax1.axhline(-b / 2, color="0.5", lw=0.8, ls=":")
    ax1.set_ylabel("d [m]")
    ax1.legend(fontsize=8)
    ax1.grid(alpha=0.3)
    ax2.plot(t, log["f_c"], color="tab:red", lw=1, label="f_c planned")
    ax2.plot(t, log["head_force"], color="tab:blue", lw=0.6, alpha=0.7, label="head force (plant)")
    ax2.set_ylabel("f_c [N]")
    ax2.set_xlabel("t [s]")
    ax2.legend(fontsize=8)
    ax2.grid(alpha=0.3)
    ax1.set_title(f"{title}: contact kept {m['contact_kept']}")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "contact.png"), dpi=110)
    plt.close(fig)

    # Speed.
    fig, ax = plt.subplots(figsize=(8, 3.5))
    shade(ax, spans)
    speed = [math.hypot(vx, vy) for vx, vy in zip(log["true_box_vx"], log["true_box_vy"])]
    ax.plot(t, speed, color="tab:blue", lw=0.6, alpha=0.6, label="box speed")
    k = 50  # 0.1 s centred average, as the speed-step metric uses
    if len(speed) > 2 * k:
        avg = [sum(speed[max(0, i - k):i + k + 1]) / len(speed[max(0, i - k):i + k + 1]) for i in range(len(speed))]
        ax.plot(t, avg, color="tab:blue", lw=1.5, label="box speed, 0.1 s average")
    ax.plot(t, log["ref_speed"], "k--", lw=1, label="set point")
    for st in m.get("speed_steps", []):
        if st["settle_s"] is not None:
            ax.axvline(st["t_s"] + st["settle_s"], color="tab:green", lw=0.8, ls=":")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("speed [m/s]")
    ax.set_title(f"{title}: speed tracking")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "speed.png"), dpi=110)
    plt.close(fig)

    # Solve times.
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for stage, color in (("stage1", "tab:purple"), ("stage2", "tab:brown")):
        ts = [ti for ti, s in zip(t, log[f"{stage}_status"]) if s != ""]
        us = [u for u, s in zip(log[f"{stage}_us"], log[f"{stage}_status"]) if s != ""]
        if us:
            ax.plot(ts, us, ".", ms=1.5, color=color, label=f"{stage.replace('stage', 'stage ')}")
    ax.set_yscale("log")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("solve time [us]")
    ax.set_title(f"{title}: solve times (wall clock)")
    ax.legend(fontsize=8, markerscale=6)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "solve.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
