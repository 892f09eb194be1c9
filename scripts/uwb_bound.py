#!/usr/bin/python3
"""The best accuracy a UWB layout allows at the end of its coverage (a Cramer-Rao lower bound).

    /usr/bin/python3 scripts/uwb_bound.py --config SIM/config.yaml --trajectory SIM/groundtruth.tum \
        --ranges SIM/uwb_ranges_truth.csv [--distance D] [--monte-carlo N [--tilt ROLL PITCH] [--threshold T]]
    /usr/bin/python3 scripts/uwb_bound.py --self-test

The question it answers: inside coverage, how well can an estimator that uses config.yaml's start prior know the
pose where the robot leaves the UWB's range sphere, from the ranges it received? The bound is optimistic on
purpose: it treats the trajectory inside coverage as known up to one rigid motion (the LiDAR-inertial odometry
without any drift of its own), so that only six numbers are unknown, the rotation dtheta (about G's x, y, z) and
the translation dp of the whole stretch, taken about the end point p_e:
    tag(t) = p_e + dp + Exp(dtheta) (tag_true(t) - p_e)
    range  = |tag(t) - anchor| + noise (uwb.range_std),   Jacobian row at zero: [u, (tag_true - p_e) x u]
with u the unit vector from the anchor to the tag. The priors are config.yaml's start prior: the start position
(init.pos_std per axis, at the trajectory's first pose), the tilt (init.rot_std about G's x and y) and the
heading (init.yaw_std about G's z). With the priors it is a Bayesian bound: it bounds the squared error averaged
over the start errors the prior allows, not the error at one fixed tilt. The NLOS ranges of the CSV (the
simulator's `nlos` column) are left out, as a filter would reject them if it could tell them: counted, they would
lower the bound by about 1 % (a filter that lets some through claims that much more than it has). The bound is
linearised at the given trajectory (re-linearised at an estimate it moves by about 1 %). Any drift of the
odometry, any unknown accelerometer bias beyond the prior only make the real uncertainty larger, so a filter
whose sigma is near this bound is using nearly all the information there is.

--monte-carlo N checks the bound and turns it into the chance of an error: N times it draws the start errors from
the prior (or, with --tilt ROLL PITCH in mrad, holds the tilt there and draws the rest), adds range noise, and
solves the maximum a posteriori problem of the exact rigid model (Gauss-Newton); it prints the mean and std of
the z error and the share of draws with |e_z| > --threshold (default 0.03 m).

Inputs: config.yaml as `liuw run` reads it (uwb.anchors, uwb.range_std, uwb.sphere_center / sphere_radius,
extrinsics.T_I_U, init.pos_std / rot_std / yaw_std); a TUM trajectory of the IMU in G (ground truth or an
estimate); a CSV with a header and the columns t (s) and anchor (its id), optionally nlos (0 / 1): the
simulator writes it as uwb_ranges_truth.csv. --distance D takes the end point at D metres along the
trajectory instead of where it first leaves the sphere, and every range up to there.
Output: the end point, the number of ranges and the bound's sigma per axis (position in cm, rotation in mrad),
with the start prior, with parts of it and without it. Exit codes: 0 ok, 2 bad input, 3 numpy / yaml missing.
"""
import argparse
import csv
import math
import os
import sys
import tempfile

try:
    import numpy as np
    import yaml
except ImportError as exc:  # pragma: no cover - depends on the machine
    print(f"uwb_bound.py: {exc}: install Debian's python3-numpy and python3-yaml and run with /usr/bin/python3",
          file=sys.stderr)
    sys.exit(3)


class BadInput(Exception):
    pass


def hat(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def exp_so3(w):
    th = np.linalg.norm(w)
    if th < 1e-12:
        return np.eye(3) + hat(w)
    k = hat(w / th)
    return np.eye(3) + math.sin(th) * k + (1.0 - math.cos(th)) * k @ k


def quat_to_R(qx, qy, qz, qw):
    n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    x, y, z, w = qx / n, qy / n, qz / n, qw / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def moved(points, p_e, dx):
    """Points after the rigid motion dx = [dp, dtheta] about p_e (exact)."""
    return p_e + dx[:3] + (np.atleast_2d(points) - p_e) @ exp_so3(dx[3:]).T


def range_row(tag, anchor, p_e):
    """d range / d [dp, dtheta] of the rigid motion about p_e, at zero."""
    u = (tag - anchor) / np.linalg.norm(tag - anchor)
    return np.concatenate([u, np.cross(tag - p_e, u)])


def start_jacobian(p_start, p_e):
    """d p_start / d [dp, dtheta] at zero."""
    return np.hstack([np.eye(3), -hat(p_start - p_e)])


PRIOR_PARTS = {"all": (True, True), "rotation": (False, True), "position": (True, False), "none": (False, False)}


def prior_information(p_start, p_e, pos_std, rot_std, yaw_std, part="all"):
    """The start position prior (per axis, at p_start) and the rotation prior, on [dp, dtheta] about p_e."""
    use_pos, use_rot = PRIOR_PARTS[part]
    info = np.zeros((6, 6))
    if use_pos:
        J = start_jacobian(p_start, p_e)
        info += J.T @ J / pos_std ** 2
    if use_rot:
        info[3:, 3:] += np.diag([1.0 / rot_std ** 2, 1.0 / rot_std ** 2, 1.0 / yaw_std ** 2])
    return info


def rows_information(rows, range_std):
    """H^T H / range_std^2 of the range rows."""
    H = np.asarray(rows, dtype=float).reshape(-1, 6)
    return H.T @ H / range_std ** 2


def bound(info):
    """Covariance of [dp, dtheta], info^-1; None where the pose is not observable."""
    if np.linalg.matrix_rank(info) < 6:
        return None
    return np.linalg.inv(info)


def _positive(path, key, v, lo=1e-9, hi=1e3):
    """A std or radius for the bound: within [lo, hi] (beyond, the information matrix under- or overflows)."""
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise BadInput(f"{path}: {key}: not a number ({v!r})")
    if not (lo <= x <= hi):
        raise BadInput(f"{path}: {key}: must be within [{lo:g}, {hi:g}] for a bound (got {v!r})")
    return x


def _vec3(path, key, v):
    try:
        a = np.array(v, dtype=float)
    except (TypeError, ValueError):
        raise BadInput(f"{path}: {key}: not three numbers ({v!r})")
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise BadInput(f"{path}: {key}: must be three finite numbers (got {v!r})")
    return a


def read_config(path):
    try:
        with open(path) as f:
            c = yaml.safe_load(f)
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise BadInput(f"{path}: {exc}")
    if not isinstance(c, dict):
        raise BadInput(f"{path}: not a YAML mapping")
    try:
        u, init = c["uwb"], c["init"]
        anchors = {}
        for k, a in enumerate(u["anchors"]):
            anchors[int(a["id"])] = _vec3(path, f"uwb.anchors[{k}].position", a["position"])
        if not anchors:
            raise BadInput(f"{path}: uwb.anchors is empty")
        t_iu = (c.get("extrinsics") or {}).get("T_I_U") or {}
        return {"anchors": anchors, "range_std": _positive(path, "uwb.range_std", u["range_std"]),
                "center": _vec3(path, "uwb.sphere_center", u["sphere_center"]),
                "radius": _positive(path, "uwb.sphere_radius", u["sphere_radius"], 1e-3, 1e6),
                "p_I_U": _vec3(path, "extrinsics.T_I_U.translation", t_iu.get("translation", [0.0, 0.0, 0.0])),
                "pos_std": _positive(path, "init.pos_std", init["pos_std"]),
                "rot_std": _positive(path, "init.rot_std", init["rot_std"]),
                "yaw_std": _positive(path, "init.yaw_std", init["yaw_std"])}
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise BadInput(f"{path}: missing or bad key {exc} (needs uwb.anchors with id and position, uwb.range_std, "
                       "uwb.sphere_center, uwb.sphere_radius, init.pos_std, init.rot_std, init.yaw_std)")


def read_tum(path):
    rows = []
    try:
        with open(path) as f:
            for n, line in enumerate(f, 1):
                s = line.strip()
                if not s or s.startswith("#"):
                    continue
                v = s.split()
                if len(v) != 8:
                    raise BadInput(f"{path}:{n}: expected 8 numbers (t x y z qx qy qz qw), got {len(v)}")
                try:
                    row = [float(x) for x in v]
                except ValueError:
                    raise BadInput(f"{path}:{n}: not a number in '{s}'")
                if not all(math.isfinite(x) for x in row):
                    raise BadInput(f"{path}:{n}: not finite: '{s}'")
                if math.sqrt(sum(x * x for x in row[4:])) < 1e-6:
                    raise BadInput(f"{path}:{n}: the quaternion is zero")
                if rows and row[0] <= rows[-1][0]:
                    raise BadInput(f"{path}:{n}: time stamps are not increasing (t = {row[0]:.6f} after "
                                   f"{rows[-1][0]:.6f})")
                rows.append(row)
    except OSError as exc:
        raise BadInput(f"{path}: {exc}")
    except UnicodeDecodeError:
        raise BadInput(f"{path}: not a text file (TUM: t x y z qx qy qz qw per line)")
    if len(rows) < 2:
        raise BadInput(f"{path}: fewer than two poses")
    return np.array(rows)


def _nlos_flag(path, n, v):
    if v is None or v.strip() == "":
        return False
    s = v.strip().lower()
    if s in ("true", "false"):
        return s == "true"
    try:
        x = float(s)
    except ValueError:
        raise BadInput(f"{path}:{n}: nlos '{v}' is neither 0 / 1 nor true / false")
    if x not in (0.0, 1.0):
        raise BadInput(f"{path}:{n}: nlos '{v}' is neither 0 / 1 nor true / false")
    return x == 1.0


def read_ranges(path, anchors):
    out = []
    try:
        with open(path, newline="") as f:
            r = csv.DictReader(f)
            for col in ("t", "anchor"):
                if col not in (r.fieldnames or []):
                    raise BadInput(f"{path}: no column '{col}' in the header (needs t, anchor; nlos optional)")
            for n, row in enumerate(r, 2):
                try:
                    t, a = float(row["t"]), int(row["anchor"])
                except (TypeError, ValueError):
                    raise BadInput(f"{path}:{n}: bad t or anchor ('{row.get('t')}', '{row.get('anchor')}')")
                if not math.isfinite(t):
                    raise BadInput(f"{path}:{n}: t is not finite")
                if a not in anchors:
                    raise BadInput(f"{path}:{n}: anchor {a} is not in the config's uwb.anchors")
                out.append((t, a, _nlos_flag(path, n, row.get("nlos")), n))
    except OSError as exc:
        raise BadInput(f"{path}: {exc}")
    except csv.Error as exc:
        raise BadInput(f"{path}: not a readable CSV ({exc})")
    except UnicodeDecodeError:
        raise BadInput(f"{path}: not a text file (CSV with the columns t, anchor[, nlos])")
    return out


def tag_positions(traj, p_I_U):
    """The tag in G at every pose: p_G_I + R_G_I p_I_U."""
    return np.array([row[1:4] + quat_to_R(*row[4:8]) @ p_I_U for row in traj])


def interpolate(t, values, tr):
    """values (one per time of t, increasing) linearly at tr, t[0] <= tr <= t[-1]."""
    k = int(np.searchsorted(t, tr))
    if k == 0:
        return values[0]
    w = (tr - t[k - 1]) / (t[k] - t[k - 1])
    return (1.0 - w) * values[k - 1] + w * values[k]


def geometry(cfg, traj, ranges, distance=None, names=("trajectory", "ranges")):
    """The end point, the start point and every range's tag and anchor up to the end point."""
    t, p = traj[:, 0], traj[:, 1:4]
    dist = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    tags = tag_positions(traj, cfg["p_I_U"])
    if distance is None:
        inside = np.linalg.norm(tags - cfg["center"], axis=1) <= cfg["radius"]
        if not inside[0]:
            raise BadInput(f"{names[0]}: starts outside uwb.sphere_center / sphere_radius: give --distance")
        out = np.nonzero(~inside)[0]
        i_end = (out[0] - 1) if len(out) else len(t) - 1  # every pose up to i_end is inside
    else:
        if not (0.0 <= distance <= dist[-1]):
            raise BadInput(f"--distance {distance}: must be within the trajectory's 0-{dist[-1]:.1f} m")
        i_end = int(np.searchsorted(dist, distance))
    t_end = t[i_end]
    g = {"t_end": t_end, "d_end": dist[i_end], "p_e": p[i_end], "p_start": p[0], "nlos_left_out": 0}
    tag_list, anchor_list = [], []
    for tr, a, nlos, line in ranges:
        if tr < t[0] or tr > t_end:
            continue
        if nlos:
            g["nlos_left_out"] += 1
            continue
        tag = interpolate(t, tags, tr)
        if np.linalg.norm(tag - cfg["anchors"][a]) < 1e-3:
            raise BadInput(f"{names[1]}:{line}: the tag is within 1 mm of anchor {a}: no direction to bound")
        tag_list.append(tag)
        anchor_list.append(cfg["anchors"][a])
    if not tag_list:
        raise BadInput(f"{names[1]}: no range between the trajectory's start and the end point (t {t[0]:.3f} - "
                       f"{t_end:.3f})")
    g["tags"], g["anchors"] = np.array(tag_list), np.array(anchor_list)
    return g


def range_information(cfg, g):
    """The information of every range of g on [dp, dtheta]."""
    return rows_information([range_row(tag, a, g["p_e"]) for tag, a in zip(g["tags"], g["anchors"])],
                            cfg["range_std"])


def start_prior(cfg, g, part="all"):
    return prior_information(g["p_start"], g["p_e"], cfg["pos_std"], cfg["rot_std"], cfg["yaw_std"], part)


def compute(cfg, g):
    """The bound's sigmas with the whole prior and with parts of it."""
    ranges_info = range_information(cfg, g)
    res = {}
    for part in PRIOR_PARTS:
        C = bound(ranges_info + start_prior(cfg, g, part))
        res[part] = None if C is None else np.sqrt(np.diag(C))
    return res


def map_estimate(cfg, g, ranges_meas, start_meas, rot_meas, iterations=8):
    """The maximum a posteriori [dp, dtheta] of the exact rigid model (Gauss-Newton, numerical Jacobian)."""
    p_e, p0 = g["p_e"], g["p_start"]
    w = np.concatenate([np.full(len(ranges_meas), 1.0 / cfg["range_std"] ** 2), np.full(3, 1.0 / cfg["pos_std"] ** 2),
                        [1.0 / cfg["rot_std"] ** 2, 1.0 / cfg["rot_std"] ** 2, 1.0 / cfg["yaw_std"] ** 2]])
    z = np.concatenate([ranges_meas, start_meas, rot_meas])

    def h(x):
        return np.concatenate([np.linalg.norm(moved(g["tags"], p_e, x) - g["anchors"], axis=1),
                               moved(p0, p_e, x)[0], x[3:]])

    x = np.zeros(6)
    for _ in range(iterations):
        f0 = h(x)
        J = np.empty((len(f0), 6))
        for j in range(6):
            e = np.zeros(6)
            e[j] = 1e-7
            J[:, j] = (h(x + e) - h(x - e)) / 2e-7
        step = np.linalg.solve(J.T @ (w[:, None] * J), J.T @ (w * (z - f0)))
        x = x + step
        if np.linalg.norm(step) < 1e-10:
            break
    return x


def draw_truth(cfg, g, rng, tilt=None):
    """A true rigid motion [dp, dtheta] from the prior: the rotation from the rotation prior (roll and pitch held at
    `tilt` if given), the start moved from p_start by a draw of the position prior."""
    p_e, p0 = g["p_e"], g["p_start"]
    th = rng.normal(size=3) * np.array([cfg["rot_std"], cfg["rot_std"], cfg["yaw_std"]])
    if tilt is not None:
        th[:2] = tilt
    start_error = rng.normal(size=3) * cfg["pos_std"]
    dp = p0 + start_error - p_e - exp_so3(th) @ (p0 - p_e)  # so that moved(p0) = p0 + start_error
    return np.concatenate([dp, th])


def monte_carlo(cfg, g, n, rng, tilt=None):
    """n draws of the truth from the prior (tilt held at [roll, pitch] rad if given); the MAP's errors (n x 6)."""
    p_e, p0 = g["p_e"], g["p_start"]
    errs = np.empty((n, 6))
    for k in range(n):
        x_true = draw_truth(cfg, g, rng, tilt)
        true_ranges = np.linalg.norm(moved(g["tags"], p_e, x_true) - g["anchors"], axis=1)
        meas = true_ranges + rng.normal(size=len(true_ranges)) * cfg["range_std"]
        x_hat = map_estimate(cfg, g, meas, p0, np.zeros(3))
        errs[k] = x_hat - x_true
    return errs


def linearised_error(cfg, g, tilt=None):
    """Mean and covariance of the MAP's error in the linear model. Drawn from the prior, the error is zero-mean with
    the bound's covariance C. With the tilt held at t, its prior rows measure 0 where the truth is t: the mean is
    -C L t (L the tilt's prior information) and the covariance C (I_all - L) C, I_all the whole information."""
    info = range_information(cfg, g) + start_prior(cfg, g)
    C = np.linalg.inv(info)
    if tilt is None:
        return np.zeros(6), C
    L = np.zeros((6, 6))
    L[3, 3] = L[4, 4] = 1.0 / cfg["rot_std"] ** 2
    t = np.zeros(6)
    t[3:5] = tilt
    return -C @ L @ t, C @ (info - L) @ C


def share_over(mean, std, threshold):
    """P(|e| > threshold) for e ~ N(mean, std^2)."""
    def phi(x):
        return 0.5 * (1.0 + math.erf(x / math.sqrt(2.0)))
    return 1.0 - phi((threshold - mean) / std) + phi((-threshold - mean) / std)


def fmt(v, scale, limit):
    return f"{scale * v:7.2f}" if v <= limit else "      -"


def print_result(g, res):
    p = g["p_e"]
    print(f"end: t {g['t_end']:.3f} s, {g['d_end']:.1f} m along, p_G_I [{p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}]; "
          f"{len(g['tags'])} ranges ({g['nlos_left_out']} NLOS left out)")
    print("bound (rigid trajectory)       sigma_x sigma_y sigma_z [cm]   rot_x  rot_y  rot_z [mrad]")
    labels = {"all": "ranges + start prior", "rotation": "ranges + rotation prior", "position": "ranges + position prior",
              "none": "ranges alone"}
    for part, label in labels.items():
        s = res[part]
        if s is None:
            print(f"  {label:<28} unobservable")
        else:
            print(f"  {label:<28}" + "".join(fmt(v, 100, 1.0) + " " for v in s[:3]) + "     " +
                  "".join(fmt(v, 1000, 0.1) for v in s[3:]))
    print("  (-: beyond 1 m or 0.1 rad, i.e. not observed; the bound is linearised)")


def self_test():
    """Closed forms, finite differences and a Monte Carlo; returns the number of failures."""
    failures = []

    def check(name, got, want, tol):
        if not abs(got - want) <= tol * max(1.0, abs(want)):
            failures.append(f"{name}: got {got:.9g}, want {want:.9g}")

    rng = np.random.default_rng(7)
    # 1. The range row and the start's Jacobian against central differences of the exact rigid motion.
    for _ in range(20):
        tag, anchor, p_e = rng.normal(size=3) * 10, rng.normal(size=3) * 10, rng.normal(size=3) * 10
        row, J, h = range_row(tag, anchor, p_e), start_jacobian(tag, p_e), 1e-6
        for j in range(6):
            e = np.zeros(6)
            e[j] = h
            fd = (np.linalg.norm(moved(tag, p_e, e) - anchor) - np.linalg.norm(moved(tag, p_e, -e) - anchor)) / (2 * h)
            check(f"row[{j}] against finite differences", row[j], fd, 1e-6)
            fd_start = (moved(tag, p_e, e)[0] - moved(tag, p_e, -e)[0]) / (2 * h)
            for i in range(3):
                check(f"start Jacobian[{i}][{j}] against finite differences", J[i, j], fd_start[i], 1e-6)
    # 2. One point z and pitch: n ranges from straight above the end point and n from straight above a point L
    # behind it; pitch prior b = 1 / s_th^2 and x, y, roll, yaw pinned. With a = n / s^2:
    # I = [[2a, a L], [a L, a L^2 + b]] on (dz, dtheta_y): sigma_z^2 = (a L^2 + b) / (a^2 L^2 + 2 a b).
    n, s, L, s_th = 50, 0.04, 12.0, 0.0025
    p_e = np.zeros(3)
    back = np.array([-L, 0.0, 0.0])
    rows = [range_row(p_e, p_e + [0, 0, 9.0], p_e)] * n + [range_row(back, back + [0, 0, 9.0], p_e)] * n
    C = bound(rows_information(rows, s) + np.diag([1e6, 1e6, 0.0, 1e6, 1.0 / s_th ** 2, 1e6]))
    a, b = n / s ** 2, 1.0 / s_th ** 2
    check("two points: sigma_z", math.sqrt(C[2, 2]), math.sqrt((a * L * L + b) / (a * a * L * L + 2 * a * b)), 1e-9)
    check("two points: sigma_pitch", math.sqrt(C[4, 4]), math.sqrt(2 * a / (a * a * L * L + 2 * a * b)), 1e-9)
    # 3. The start prior's lever: only the start prior, at L behind the end point, and the rotation prior. A turn
    # about G's y lifts the point behind (dz_start = dz + L dtheta_y), so with the start held: sigma_z^2 =
    # pos_std^2 + L^2 s_th^2 and cov(dz, dtheta_y) = -L s_th^2 (a flipped lever flips that sign).
    ps = 0.01
    C = np.linalg.inv(prior_information(back, p_e, ps, s_th, s_th))
    check("start prior: sigma_z", math.sqrt(C[2, 2]), math.sqrt(ps ** 2 + L * L * s_th ** 2), 1e-9)
    check("start prior: cov(dz, dtheta_y)", C[2, 4] / (L * s_th ** 2), -1.0, 1e-9)
    # 4. The Monte Carlo of the MAP against the linear model (three anchors beside a 20 m drive, chosen so that
    # the six sigmas differ): every axis's mean and std, with the start errors drawn from the prior and with the
    # tilt held. 400 draws: a std's relative standard error is about 1 / sqrt(800) = 3.5 % (allow 14 %), a
    # mean's std / 20 (allow 4 of them).
    g = {"p_e": np.array([20.0, 0.0, 0.0]), "p_start": np.zeros(3), "t_end": 0.0, "d_end": 20.0, "nlos_left_out": 0}
    xs = np.linspace(0.0, 20.0, 60)
    g["tags"] = np.array([[x, 0.0, 0.0] for x in xs for _ in range(3)])
    g["anchors"] = np.array([[3.0, 2.0, 4.0], [5.0, -2.0, -3.0], [4.0, 1.5, -3.0]] * len(xs))
    cfg = {"range_std": 0.05, "pos_std": 0.02, "rot_std": 0.003, "yaw_std": 0.006}
    for tilt in (None, np.array([0.004, -0.003])):
        mean, cov = linearised_error(cfg, g, tilt)
        e = monte_carlo(cfg, g, 400, np.random.default_rng(3 if tilt is None else 4), tilt)
        what = "drawn" if tilt is None else "held"
        for j in range(6):
            sd = math.sqrt(cov[j, j])
            if sd < 1e-9:  # the roll, held, about the drive's own line: the ranges see it only to second order
                check(f"Monte Carlo, tilt {what}: axis {j} constant", float(np.std(e[:, j])) / cfg["rot_std"], 0.0, 0.01)
                check(f"Monte Carlo, tilt {what}: axis {j} mean", (float(np.mean(e[:, j])) - mean[j]) / cfg["rot_std"],
                      0.0, 0.01)
                continue
            check(f"Monte Carlo, tilt {what}: std of axis {j}", float(np.std(e[:, j])) / sd, 1.0, 0.14)
            check(f"Monte Carlo, tilt {what}: mean of axis {j}", (float(np.mean(e[:, j])) - mean[j]) / sd, 0.0, 0.2)
    # The geometry must make these checks bite: the held tilt moves z by a good part of its sigma, and the
    # position sigmas differ by more than the tolerance (an error taken on the wrong axis would show).
    mean_held, cov_held = linearised_error(cfg, g, np.array([0.004, -0.003]))
    if abs(mean_held[2]) < 0.5 * math.sqrt(cov_held[2, 2]):
        failures.append("case 4's geometry: the held tilt hardly moves z")
    sig = np.sort(np.sqrt(np.diag(linearised_error(cfg, g)[1]))[:3])
    if np.min(sig[1:] / sig[:-1]) < 1.3:
        failures.append(f"case 4's geometry: position sigmas too alike ({sig})")
    check("share_over: a centred N(0, 1) over 1.96", share_over(0.0, 1.0, 1.959964), 0.05, 1e-6)
    # The truth's draws follow the prior the MAP uses: the start's error and the rotation, axis by axis (2000
    # draws: 1.6 % relative standard error of a std; allow 6 %).
    r = np.random.default_rng(5)
    truths = np.array([draw_truth(cfg, g, r) for _ in range(2000)])
    start_errors = np.array([moved(g["p_start"], g["p_e"], x)[0] - g["p_start"] for x in truths])
    for j in range(3):
        check(f"drawn start error, axis {j}: std", float(np.std(start_errors[:, j])) / cfg["pos_std"], 1.0, 0.06)
    for j, want in enumerate((cfg["rot_std"], cfg["rot_std"], cfg["yaw_std"])):
        check(f"drawn rotation, axis {j}: std", float(np.std(truths[:, 3 + j])) / want, 1.0, 0.06)
    # 5. Through the files: the tag at the centre of six anchors on the axes, n ranges each. The IMU is turned
    # 90 deg about z with T_I_U = [0.5, 0, 0], so the tag is 0.5 m along G's y from it: the IMU stands at
    # (0, -0.5, 0). With the rotation pinned by its prior, the IMU and the tag move alike and per axis
    # 1 / sigma_p^2 = 2 n / range_std^2 + 1 / pos_std^2. Without a prior the rotation is not observed (all the
    # ranges come from one point).
    with tempfile.TemporaryDirectory() as d:
        anchors = [[10, 0, 0], [-10, 0, 0], [0, 10, 0], [0, -10, 0], [0, 0, 10], [0, 0, -10]]
        cfg = {"uwb": {"range_std": 0.05, "sphere_center": [0, 0, 0], "sphere_radius": 30.0,
                       "anchors": [{"id": 100 + i, "position": a} for i, a in enumerate(anchors)]},
               "init": {"pos_std": 0.02, "rot_std": 1e-7, "yaw_std": 1e-7},
               "extrinsics": {"T_I_U": {"translation": [0.5, 0.0, 0.0], "quaternion_xyzw": [0, 0, 0, 1]}}}
        with open(os.path.join(d, "config.yaml"), "w") as f:
            yaml.safe_dump(cfg, f)
        qz = math.sqrt(0.5)
        with open(os.path.join(d, "gt.tum"), "w") as f:
            for k in range(101):
                f.write(f"{100 + 0.1 * k:.3f} 0 -0.5 0 0 0 {qz:.12f} {qz:.12f}\n")
        n_each = 30
        with open(os.path.join(d, "ranges.csv"), "w") as f:
            f.write("t,anchor,nlos\n")
            for k in range(6 * n_each):
                f.write(f"{100.05 + 0.05 * k:.3f},{100 + k % 6},{'0.0' if k % 2 else 'false'}\n")
            f.write("100.5,100,1\n")  # left out
            f.write("120.0,100,0\n")  # after the trajectory: not counted
        c = read_config(os.path.join(d, "config.yaml"))
        geo = geometry(c, read_tum(os.path.join(d, "gt.tum")), read_ranges(os.path.join(d, "ranges.csv"), c["anchors"]))
        check("six anchors: tag from T_I_U and the yaw", float(np.max(np.abs(geo["tags"] - [0.0, 0.0, 0.0]))), 0.0, 1e-9)
        check("six anchors: ranges counted", len(geo["tags"]), 6 * n_each, 0)
        check("six anchors: NLOS left out", geo["nlos_left_out"], 1, 0)
        res = compute(c, geo)
        want_p = 1.0 / math.sqrt(2 * n_each / 0.05 ** 2 + 1 / 0.02 ** 2)
        for j in range(3):
            check(f"six anchors: sigma_p[{j}]", res["all"][j], want_p, 1e-6)
        check("six anchors: no prior, rotation unobservable", 1.0 if res["none"] is None else 0.0, 1.0, 0)
        # 6. The end point: a drive along x out of the sphere (radius 30 m about the origin), and --distance.
        with open(os.path.join(d, "drive.tum"), "w") as f:
            for k in range(101):
                f.write(f"{100 + 0.1 * k:.3f} {0.5 * k:.3f} -0.5 0 0 0 {qz:.12f} {qz:.12f}\n")
        drive = read_tum(os.path.join(d, "drive.tum"))
        rr = read_ranges(os.path.join(d, "ranges.csv"), c["anchors"])
        check("drive: the last pose inside the sphere (<= radius)", geometry(c, drive, rr)["d_end"], 30.0, 1e-9)
        check("drive: --distance 12", geometry(c, drive, rr, 12.0)["d_end"], 12.0, 1e-9)
        check("interpolation halfway", interpolate(np.array([0.0, 1.0]), np.array([[0.0], [4.0]]), 0.25)[0], 1.0, 1e-12)
        # Bad files name themselves and their line.
        cases = [("bad.tum", "1 2 3\n", read_tum, "bad.tum:1"),
                 ("q0.tum", "1 0 0 0 0 0 0 0\n2 0 0 0 0 0 0 1\n", read_tum, "q0.tum:1"),
                 ("bin.tum", b"\xff\xfe\x00", read_tum, "bin.tum"),
                 ("nlos.csv", "t,anchor,nlos\n1,100,maybe\n", lambda p: read_ranges(p, c["anchors"]), "nlos.csv:2"),
                 ("std0.yaml", yaml.safe_dump({**cfg, "uwb": {**cfg["uwb"], "range_std": 0}}), read_config,
                  "uwb.range_std"),
                 ("c2.yaml", yaml.safe_dump({**cfg, "uwb": {**cfg["uwb"], "sphere_center": [0, 0]}}), read_config,
                  "uwb.sphere_center")]
        for name, text, reader, want in cases:
            path = os.path.join(d, name)
            with open(path, "wb") as f:
                f.write(text if isinstance(text, bytes) else text.encode())
            try:
                reader(path)
                failures.append(f"{name} was accepted")
            except BadInput as exc:
                if want not in str(exc):
                    failures.append(f"{name}: the error does not say '{want}': {exc}")
    for f in failures:
        print("FAIL", f)
    print(f"uwb_bound.py self-test: {'ok' if not failures else str(len(failures)) + ' failure(s)'}")
    return len(failures)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config")
    ap.add_argument("--trajectory")
    ap.add_argument("--ranges")
    ap.add_argument("--distance", type=float, help="the end point at this many metres along the trajectory")
    ap.add_argument("--monte-carlo", type=int, default=0, metavar="N", help="draws of the MAP estimate's z error")
    ap.add_argument("--tilt", type=float, nargs=2, metavar=("ROLL", "PITCH"),
                    help="with --monte-carlo: the true tilt about G's x and y in mrad (else drawn from the prior)")
    ap.add_argument("--threshold", type=float, default=0.03, help="with --monte-carlo: |e_z| counted over it [m]")
    ap.add_argument("--seed", type=int, default=1, help="with --monte-carlo")
    ap.add_argument("--self-test", action="store_true")
    a = ap.parse_args()
    if a.self_test:
        return 1 if self_test() else 0
    if not (a.config and a.trajectory and a.ranges):
        ap.error("--config, --trajectory and --ranges are required (or --self-test)")
    if a.monte_carlo < 0 or not a.threshold > 0 or a.seed < 0:
        ap.error("--monte-carlo and --seed must be >= 0, --threshold > 0")
    if a.tilt is not None and not all(math.isfinite(v) and abs(v) < 100.0 for v in a.tilt):
        ap.error("--tilt: two finite angles in mrad, each under 100")
    try:
        cfg = read_config(a.config)
        g = geometry(cfg, read_tum(a.trajectory), read_ranges(a.ranges, cfg["anchors"]), a.distance,
                     (a.trajectory, a.ranges))
    except BadInput as exc:
        print(f"uwb_bound.py: {exc}", file=sys.stderr)
        return 2
    print_result(g, compute(cfg, g))
    if a.monte_carlo:
        tilt = None if a.tilt is None else np.array(a.tilt) / 1000.0
        e = monte_carlo(cfg, g, a.monte_carlo, np.random.default_rng(a.seed), tilt)[:, 2]
        mean, cov = linearised_error(cfg, g, tilt)
        m, sd = mean[2], math.sqrt(cov[2, 2])
        what = "drawn from the prior" if tilt is None else f"held at roll {a.tilt[0]:+.2f}, pitch {a.tilt[1]:+.2f} mrad"
        print(f"Monte Carlo, {a.monte_carlo} draws (tilt {what}; MAP of the exact rigid model): e_z mean "
              f"{100 * np.mean(e):+.2f} cm, std {100 * np.std(e):.2f} cm; |e_z| > {100 * a.threshold:.1f} cm in "
              f"{100 * np.mean(np.abs(e) > a.threshold):.1f} % of the draws")
        print(f"linear model: e_z mean {100 * m:+.2f} cm, std {100 * sd:.2f} cm; |e_z| > {100 * a.threshold:.1f} cm "
              f"with probability {100 * share_over(m, sd, a.threshold):.1f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
