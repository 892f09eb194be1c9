#!/usr/bin/python3
"""Figures of `liuw report` (run by it with /usr/bin/python3, Debian's numpy + matplotlib, Agg backend).

Input: the folder written by the C++ side (eval/src/report.cpp):
  index.json      {"runs": [{"label", "series", "gt", "points", "threshold_p", "t0", "t_first", "t_last",
                             "map", "map_figure", "anchors": [{"id", "p_G"}], "zones": [{"center", "radius"}],
                             "consistency"}]}
  run_<k>.csv     t,x,y,z,var_px,var_py,var_pz,sigma_p_max,dist,mode   (one row per scan, absolute t)
  consistency_<k>.csv  t,e_along,s_along,...,e_yaw,s_yaw,e_x,...,s_z,mode   (error and sigma per axis; "" in index.json when
                  the run has no ground truth or no full covariance)
  gt_<j>.csv      t,x,y,z   (ground truth, IMU position in G)
  points_<j>.csv  t,x,y,z   (control points)
  "map" is the run's map.pcd (binary x y z float32, as liuw writes it), "" when it has none.
Output (in --out): fig_xz_time.png (cf. the paper's Fig. 7), fig_covariance.png (Fig. 9),
fig_top_view.png, fig_modes.png, fig_consistency.png (error against +-3 sigma per axis, when any run has the
data), and fig_map_<k>.png (top and side view of run k's map).
Times are seconds after each run's t0 (its first message); ground truth and control points are cut to the
span of the runs that use them.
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
ROOF_CUT = 1.2  # top view: points more than this above the trajectory (the roof) are left out [m]
MAX_MAP_POINTS = 2000000  # more are subsampled (evenly, fixed seed) for drawing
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


def read_pcd(path):
    """x, y, z (N x 3) of a PCD whose first fields are x y z float32, DATA binary or ascii."""
    try:
        with open(path, "rb") as f:
            header = {}
            while True:
                line = f.readline()
                if not line:
                    fail(f"{path}: not a PCD file (no DATA line)")
                words = line.decode("ascii", "replace").split()
                if not words or words[0].startswith("#"):
                    continue
                header[words[0]] = words[1:]
                if words[0] == "DATA":
                    break
            data = f.read()
    except OSError as exc:
        fail(f"cannot read {path}: {exc}")
    fields, sizes = header.get("FIELDS", []), [int(v) for v in header.get("SIZE", [])]
    counts = [int(v) for v in header.get("COUNT", ["1"] * len(fields))]
    n = int(header.get("POINTS", ["0"])[0])
    if fields[:3] != ["x", "y", "z"] or header.get("TYPE", [])[:3] != ["F", "F", "F"] or sizes[:3] != [4, 4, 4]:
        fail(f"{path}: PCD fields must start with x y z float32")
    if header["DATA"] == ["ascii"]:
        values = np.array(data.split(), dtype=float)
        return values.reshape(n, -1)[:, :3] if n else np.zeros((0, 3))
    if header["DATA"] != ["binary"]:
        fail(f"{path}: PCD DATA {header['DATA']} is not supported (binary or ascii)")
    stride = sum(s * c for s, c in zip(sizes, counts))
    if len(data) < n * stride:
        fail(f"{path}: PCD data truncated ({len(data)} bytes for {n} points)")
    rows = np.frombuffer(data[: n * stride], dtype=np.uint8).reshape(n, stride)
    return rows[:, :12].copy().view("<f4").reshape(n, 3).astype(float)


def cut_to_span(cols, lo, hi, t0):
    """The rows of a t,x,y,z table with lo <= t <= hi, with "t_rel" = t - t0 added."""
    keep = (cols["t"] >= lo) & (cols["t"] <= hi)
    out = {k: v[keep] for k, v in cols.items()}
    out["t_rel"] = out["t"] - t0
    return out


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
                 "gt_name": run.get("gt", ""), "points_name": run.get("points", ""),
                 "map": run.get("map", ""), "map_figure": run.get("map_figure", ""),
                 "anchors": run.get("anchors", []), "zones": run.get("zones", []),
                 "consistency": (read_csv(os.path.join(data_dir, run["consistency"]))
                                 if run.get("consistency") else None)}
        s = entry["series"]
        entry["t0"] = run.get("t0") if isinstance(run.get("t0"), (int, float)) else (s["t"][0] if len(s["t"]) else 0)
        entry["t_first"] = run.get("t_first", s["t"][0] if len(s["t"]) else 0.0)
        entry["t_last"] = run.get("t_last", s["t"][-1] if len(s["t"]) else 0.0)
        s["t_rel"] = s["t"] - entry["t0"]
        if entry["consistency"] is not None:
            entry["consistency"]["t_rel"] = entry["consistency"]["t"] - entry["t0"]
        runs.append(entry)
    if not runs:
        fail(f"{index_path}: no runs")
    # Ground truth and control points: read once per file, cut to the span of the runs that use them, times
    # relative to the first of these runs.
    for key in ("gt", "points"):
        users = {}
        for run in runs:
            if run[key + "_name"]:
                users.setdefault(run[key + "_name"], []).append(run)
        for name, using in users.items():
            cols = read_csv(os.path.join(data_dir, name))
            lo, hi = min(r["t_first"] for r in using) - 0.05, max(r["t_last"] for r in using) + 0.05
            cut = cut_to_span(cols, lo, hi, using[0]["t0"])
            for run in using:
                run[key] = cut
        for run in runs:
            run.setdefault(key, None)
    return runs


def time_label(runs):
    """The x label of time axes: seconds after the first message, t0 printed once (per run if they differ)."""
    t0s = sorted({round(r["t0"], 9) for r in runs})
    if len(t0s) == 1:
        return f"time since the first message [s]   (t0 = {t0s[0]:.6f})"
    return "time since each run's first message [s]"


def distinct(runs, key):
    """The distinct ground truths / control-point sets (by file name), in run order."""
    seen, out = set(), []
    for run in runs:
        name = run[key + "_name"]
        if name and name not in seen and run[key] is not None:
            seen.add(name)
            out.append(run[key])
    return out


def fig_xz_time(runs, path):
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for axis, coord in zip(axes, ["x", "z"]):
        for k, gt in enumerate(distinct(runs, "gt")):
            axis.plot(gt["t_rel"], gt[coord], "k--", lw=1.2, label="ground truth" if k == 0 else None)
        for k, pts in enumerate(distinct(runs, "points")):
            axis.plot(pts["t_rel"], pts[coord], "k*", ms=8, label="control points" if k == 0 else None)
        for run in runs:
            s = run["series"]
            axis.plot(s["t_rel"], s[coord], lw=1.0, label=run["label"])
        axis.set_ylabel(f"{coord.upper()} [m]")
        axis.grid(True, alpha=0.3)
    axes[-1].set_xlabel(time_label(runs))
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
                axis.scatter(s["t_rel"][mask], np.full(mask.sum(), row), marker="|", s=200,
                             color=MODE_COLOURS[mode])
        other = ~np.isin(s["mode"], MODES)
        if np.any(other):
            axis.scatter(s["t_rel"][other], np.full(other.sum(), row), marker="|", s=200, color="k")
    handles = [plt.Line2D([], [], color=MODE_COLOURS[m], lw=6, label=m) for m in MODES if m in used]
    axis.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.35 if len(runs) < 3 else -0.2),
                ncol=len(handles) or 1, fontsize=8)
    axis.set_yticks(range(len(runs)))
    axis.set_yticklabels([r["label"] for r in runs])
    axis.set_ylim(-0.5, len(runs) - 0.5)
    axis.invert_yaxis()
    axis.set_xlabel(time_label(runs))
    axis.set_title("Motion mode per scan")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def fig_consistency(runs, path):
    """Per axis the error of every run and its own +-3 sigma (OpenVINS' ov_eval style); none without the data."""
    with_data = [r for r in runs if r["consistency"] is not None and len(r["consistency"]["t"])]
    if not with_data:
        return
    axes_names = [("along", "along the roadway [m]", 1.0), ("lateral", "lateral [m]", 1.0),
                  ("vertical", "vertical [m]", 1.0), ("roll", "roll [deg]", 180.0 / math.pi),
                  ("pitch", "pitch [deg]", 180.0 / math.pi), ("yaw", "yaw [deg]", 180.0 / math.pi)]
    fig, axes = plt.subplots(6, 1, figsize=(9, 13), sharex=True)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for axis, (name, ylabel, scale) in zip(axes, axes_names):
        for k, run in enumerate(with_data):
            c = run["consistency"]
            col = colors[k % len(colors)]
            e, s = c["e_" + name] * scale, 3.0 * c["s_" + name] * scale
            inside = 100.0 * np.mean(np.abs(e) <= s) if len(e) else 0.0
            axis.plot(c["t_rel"], e, color=col, lw=1.0, label=f"{run['label']} ({inside:.1f} % within 3$\\sigma$)")
            axis.plot(c["t_rel"], s, color=col, lw=0.8, ls="--")
            axis.plot(c["t_rel"], -s, color=col, lw=0.8, ls="--")
        axis.set_ylabel(ylabel)
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper left", fontsize=7)
    axes[-1].set_xlabel(time_label(runs))
    axes[0].set_title("Error (solid) against the filter's own $\\pm3\\sigma$ (dashed)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def along_track(traj_xyz):
    """Cumulative path length at each pose, and the poses kept for the projection (at most one per 0.25 m)."""
    steps = np.linalg.norm(np.diff(traj_xyz, axis=0), axis=1) if len(traj_xyz) > 1 else np.zeros(0)
    s = np.concatenate([[0.0], np.cumsum(steps)])
    keep, last = [], -1e9
    for i, v in enumerate(s):
        if v - last >= 0.25 or i == len(s) - 1:
            keep.append(i)
            last = v
    return s, np.array(keep, dtype=int)


def project(points_xy, traj_xy, chunk=4096):
    """Index (into traj_xy) of the nearest trajectory pose, in x-y, of every point."""
    out = np.empty(len(points_xy), dtype=int)
    for a in range(0, len(points_xy), chunk):
        d = ((points_xy[a:a + chunk, None, :] - traj_xy[None, :, :]) ** 2).sum(axis=2)
        out[a:a + chunk] = np.argmin(d, axis=1)
    return out


def fig_map(run, path):
    """Top view (the roof left out) and side view along the trajectory of the run's map.pcd, coloured by height,
    with the trajectory, the ground truth, the UWB anchors and zones and the control points."""
    pts = read_pcd(run["map"])
    if len(pts) == 0:
        return False
    if len(pts) > MAX_MAP_POINTS:
        pts = pts[np.random.default_rng(0).choice(len(pts), MAX_MAP_POINTS, replace=False)]
    s_run = run["series"]
    traj = np.column_stack([s_run["x"], s_run["y"], s_run["z"]])
    s_traj, keep = along_track(traj)
    ref = traj[keep]
    nearest = keep[project(pts[:, :2], ref[:, :2])]
    s_pts, h = s_traj[nearest], pts[:, 2] - traj[nearest, 2]

    def s_of(xyz):
        xyz = np.atleast_2d(np.asarray(xyz, dtype=float))
        return s_traj[keep[project(xyz[:, :2], ref[:, :2])]]

    # The top view's height follows the data's aspect (x-y extent of the map and the zones).
    lo, hi = pts[:, :2].min(axis=0), pts[:, :2].max(axis=0)
    for zone in run["zones"]:
        c, r = np.asarray(zone["center"][:2], dtype=float), zone["radius"]
        lo, hi = np.minimum(lo, c - r), np.maximum(hi, c + r)
    span = np.maximum(hi - lo, 1.0)
    top_height = float(np.clip(8.5 * span[1] / span[0], 2.5, 11.0))
    fig, (top, side) = plt.subplots(2, 1, figsize=(10, top_height + 4.0),
                                    gridspec_kw={"height_ratios": [top_height, 3.0]})
    vmin, vmax = np.percentile(pts[:, 2], [1, 99]) if len(pts) > 10 else (pts[:, 2].min(), pts[:, 2].max())
    plan = h <= ROOF_CUT
    order = np.argsort(pts[plan, 2])
    sc = top.scatter(pts[plan, 0][order], pts[plan, 1][order], c=pts[plan, 2][order], s=1.0, marker=".",
                     linewidths=0, cmap="viridis", vmin=vmin, vmax=vmax, rasterized=True)
    gt = run["gt"]
    if gt is not None and len(gt["t"]):
        top.plot(gt["x"], gt["y"], "k--", lw=1.0, label="ground truth")
    top.plot(traj[:, 0], traj[:, 1], color="tab:red", lw=1.4, label=f"trajectory ({run['label']})")
    for k, zone in enumerate(run["zones"]):
        c, r = zone["center"], zone["radius"]
        top.add_patch(plt.Circle((c[0], c[1]), r, fill=False, ls=":", lw=1.5, color="tab:orange",
                                 label="UWB zone" if k == 0 else None))
    for k, a in enumerate(run["anchors"]):
        p = a["p_G"]
        top.plot(p[0], p[1], "^", color="tab:orange", mec="k", ms=9, label="UWB anchors" if k == 0 else None)
        top.annotate(str(a["id"]), (p[0], p[1]), textcoords="offset points", xytext=(5, 5), fontsize=8)
    pts_cp = run["points"]
    if pts_cp is not None and len(pts_cp["t"]):
        top.plot(pts_cp["x"], pts_cp["y"], "*", color="white", mec="k", ms=11, label="control points")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.set_aspect("equal", adjustable="box")
    margin = 0.03 * span.max()
    top.set_xlim(lo[0] - margin, hi[0] + margin)
    top.set_ylim(lo[1] - margin, hi[1] + margin)
    top.grid(True, alpha=0.3)
    top.legend(loc="best", fontsize=8)
    top.set_title(f"Map of {run['label']} ({len(pts)} points): top view, points up to {ROOF_CUT:g} m above "
                  "the trajectory")
    fig.colorbar(sc, ax=top, label="z [m]", shrink=0.8)

    order = np.argsort(pts[:, 2])
    side.scatter(s_pts[order], pts[order, 2], c=pts[order, 2], s=1.0, marker=".", linewidths=0, cmap="viridis",
                 vmin=vmin, vmax=vmax, rasterized=True)
    side.plot(s_traj, traj[:, 2], color="tab:red", lw=1.4)
    for k, zone in enumerate(run["zones"]):
        inside = np.linalg.norm(traj - np.asarray(zone["center"], dtype=float), axis=1) <= zone["radius"]
        if np.any(inside):
            side.fill_between(s_traj, 0, 1, where=inside, color="tab:orange", alpha=0.12,
                              transform=side.get_xaxis_transform(), label="in the UWB zone" if k == 0 else None)
    if run["anchors"]:
        a_xyz = np.array([a["p_G"] for a in run["anchors"]], dtype=float)
        side.plot(s_of(a_xyz), a_xyz[:, 2], "^", color="tab:orange", mec="k", ms=9)
    if pts_cp is not None and len(pts_cp["t"]):
        cp_xyz = np.column_stack([pts_cp["x"], pts_cp["y"], pts_cp["z"]])
        side.plot(s_of(cp_xyz), cp_xyz[:, 2], "*", color="white", mec="k", ms=11)
    side.set_xlabel("distance along the trajectory [m] (points projected on its nearest pose)")
    side.set_ylabel("z [m]")
    side.grid(True, alpha=0.3)
    if run["zones"]:
        side.legend(loc="best", fontsize=8)
    side.set_title("Side view along the trajectory (longitudinal section)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return True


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
    fig_consistency(runs, os.path.join(args.out, "fig_consistency.png"))
    for run in runs:
        if run["map"] and run["map_figure"]:
            fig_map(run, os.path.join(args.out, run["map_figure"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
