#!/usr/bin/python3
"""Figures of `liuw report` (run by it with /usr/bin/python3, Debian's numpy + matplotlib, Agg backend).

Input: the folder written by the C++ side (eval/src/report.cpp):
  index.json      {"runs": [{"label", "series", "gt", "points", "threshold_p"}, ...]}
  run_<k>.csv     t,x,y,z,var_px,var_py,var_pz,sigma_p_max,dist,mode   (one row per scan)
  gt_<j>.csv      t,x,y,z   (ground truth, IMU position in G)
  points_<j>.csv  t,x,y,z   (control points)
Output (in --out): fig_xz_time.png (cf. the paper's Fig. 7), fig_covariance.png (Fig. 9),
fig_top_view.png, fig_modes.png.
Exit codes: 0 ok, 2 bad input, 3 matplotlib/numpy missing.
"""
import argparse
import json
import math
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
except ImportError as exc:  # pragma: no cover - depends on the machine
    print(f"report.py: {exc}: install Debian's python3-matplotlib and python3-numpy "
          "and run with /usr/bin/python3", file=sys.stderr)
    sys.exit(3)

MODES = ["INIT", "LIU", "LIO", "LIW"]
MODE_COLOURS = {"INIT": "tab:gray", "LIU": "tab:green", "LIO": "tab:red", "LIW": "tab:blue"}


def fail(message):
    print(f"report.py: {message}", file=sys.stderr)
    sys.exit(2)


def read_csv(path):
    """Dict column -> numpy array (floats; the 'mode' column stays strings)."""
    try:
        with open(path, encoding="utf-8") as f:
            header = f.readline().strip().split(",")
            rows = [line.rstrip("\n").split(",") for line in f if line.strip()]
    except OSError as exc:
        fail(f"cannot read {path}: {exc}")
    cols = {}
    for i, name in enumerate(header):
        values = [r[i] if i < len(r) else "" for r in rows]
        if name == "mode":
            cols[name] = np.array(values)
        else:
            try:
                cols[name] = np.array([float(v) for v in values])
            except ValueError as exc:
                fail(f"{path}: column {name}: {exc}")
    return cols


def load(data_dir):
    index_path = os.path.join(data_dir, "index.json")
    try:
        with open(index_path, encoding="utf-8") as f:
            index = json.load(f)
    except (OSError, ValueError) as exc:
        fail(f"cannot read {index_path}: {exc}")
    runs = []
    for run in index.get("runs", []):
        entry = {"label": run["label"], "threshold_p": run.get("threshold_p"),
                 "series": read_csv(os.path.join(data_dir, run["series"])),
                 "gt_name": run.get("gt", ""), "points_name": run.get("points", "")}
        entry["gt"] = read_csv(os.path.join(data_dir, entry["gt_name"])) if entry["gt_name"] else None
        entry["points"] = (read_csv(os.path.join(data_dir, entry["points_name"]))
                           if entry["points_name"] else None)
        runs.append(entry)
    if not runs:
        fail(f"{index_path}: no runs")
    return runs


def distinct(runs, key):
    """The distinct ground truths / control-point sets (by file name), in run order."""
    seen, out = set(), []
    for run in runs:
        name = run[key + "_name"]
        if name and name not in seen:
            seen.add(name)
            out.append(run[key])
    return out


def fig_xz_time(runs, path):
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for axis, coord in zip(axes, ["x", "z"]):
        for k, gt in enumerate(distinct(runs, "gt")):
            axis.plot(gt["t"], gt[coord], "k--", lw=1.2, label="ground truth" if k == 0 else None)
        for k, pts in enumerate(distinct(runs, "points")):
            axis.plot(pts["t"], pts[coord], "k*", ms=8, label="control points" if k == 0 else None)
        for run in runs:
            s = run["series"]
            axis.plot(s["t"], s[coord], lw=1.0, label=run["label"])
        axis.set_ylabel(f"{coord.upper()} [m]")
        axis.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    axes[0].legend(loc="best", fontsize=8)
    axes[0].set_title("Position against time (cf. Fig. 7)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def fig_covariance(runs, path):
    # Panels 1-3: the position covariance along x, y and z of G (the paper's Fig. 9 plots X and Z; the default
    # scenario's inner tunnel runs along y after the junction, so y is shown too). Panel 4: the degeneracy measure
    # sigma_p_max of eq. (16) against the threshold D_p of eq. (17), in the units of the chosen normalisation.
    fig, axes = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
    thresholds = sorted({r["threshold_p"] for r in runs
                         if isinstance(r["threshold_p"], (int, float)) and math.isfinite(r["threshold_p"])})
    for axis, coord in zip(axes[:3], ["x", "y", "z"]):
        for run in runs:
            s = run["series"]
            values = np.clip(s[f"var_p{coord}"], 1e-12, None)  # log scale: keep zeros visible
            axis.plot(s["dist"], values, lw=1.0, label=run["label"])
        axis.set_yscale("log")
        axis.set_ylabel(f"cov {coord.upper()} [m$^2$]")
        axis.grid(True, which="both", alpha=0.3)
    axis = axes[3]
    for run in runs:
        s = run["series"]
        axis.plot(s["dist"], s["sigma_p_max"], lw=1.0, label=run["label"])
    for k, thr in enumerate(thresholds):
        if thr > 0:
            axis.axhline(thr, color="k", ls=":", lw=1.2, label="threshold $D_p^{thre}$" if k == 0 else None)
    axis.set_ylabel("$\\sigma_{p,max}$ (eq. 16)")
    axis.grid(True, which="both", alpha=0.3)
    axis.legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("distance along the tunnel [m]")
    axes[0].legend(loc="best", fontsize=8)
    axes[0].set_title("Position covariance and degeneracy along the tunnel (cf. Fig. 9)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def fig_top_view(runs, path):
    fig, axis = plt.subplots(figsize=(9, 5))
    for k, gt in enumerate(distinct(runs, "gt")):
        axis.plot(gt["x"], gt["y"], "k--", lw=1.2, label="ground truth" if k == 0 else None)
    for k, pts in enumerate(distinct(runs, "points")):
        axis.plot(pts["x"], pts["y"], "k*", ms=8, label="control points" if k == 0 else None)
    for run in runs:
        s = run["series"]
        axis.plot(s["x"], s["y"], lw=1.0, label=run["label"])
    axis.set_xlabel("x [m]")
    axis.set_ylabel("y [m]")
    axis.set_aspect("equal", adjustable="datalim")
    axis.grid(True, alpha=0.3)
    axis.legend(loc="best", fontsize=8)
    axis.set_title("Top view")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def fig_modes(runs, path):
    fig, axis = plt.subplots(figsize=(9, 1.0 + 0.6 * len(runs)))
    used = set()
    for row, run in enumerate(runs):
        s = run["series"]
        for mode in MODES:
            mask = s["mode"] == mode
            if np.any(mask):
                used.add(mode)
                axis.scatter(s["t"][mask], np.full(mask.sum(), row), marker="|", s=200,
                             color=MODE_COLOURS[mode])
        other = ~np.isin(s["mode"], MODES)
        if np.any(other):
            axis.scatter(s["t"][other], np.full(other.sum(), row), marker="|", s=200, color="k")
    handles = [plt.Line2D([], [], color=MODE_COLOURS[m], lw=6, label=m) for m in MODES if m in used]
    axis.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.35 if len(runs) < 3 else -0.2),
                ncol=len(handles) or 1, fontsize=8)
    axis.set_yticks(range(len(runs)))
    axis.set_yticklabels([r["label"] for r in runs])
    axis.set_ylim(-0.5, len(runs) - 0.5)
    axis.invert_yaxis()
    axis.set_xlabel("time [s]")
    axis.set_title("Motion mode per scan")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True, help="folder with index.json and the CSVs")
    parser.add_argument("--out", required=True, help="folder for the PNGs")
    args = parser.parse_args()
    runs = load(args.data)
    os.makedirs(args.out, exist_ok=True)
    fig_xz_time(runs, os.path.join(args.out, "fig_xz_time.png"))
    fig_covariance(runs, os.path.join(args.out, "fig_covariance.png"))
    fig_top_view(runs, os.path.join(args.out, "fig_top_view.png"))
    fig_modes(runs, os.path.join(args.out, "fig_modes.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
