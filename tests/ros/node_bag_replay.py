#!/usr/bin/python3
"""Integration test of liuw_node against `liuw run` on the same simulated bag, and of the node's saved outputs.

1. `liuw sim SCENARIO --out TMP/sim` writes TMP/sim/data.bag and TMP/sim/config.yaml;
   `liuw run` on them writes TMP/run/{trajectory.tum, scans.csv, map.pcd, run_info.json}.
2. A ROS master on a free loopback port (`rosmaster --core -p PORT`), /use_sim_time true, three nodes on the same
   topics: `liuw_node` (default ~output_dir, i.e. $ROS_HOME/liuw/<start time>), `liuw_node_int` in namespace
   /int (~checkpoint_period 0: saves only on ~save and at shutdown) and `liuw_node_kill` in /kill
   (~checkpoint_period CHECKPOINT), `rosbag record /liuw/odometry /liuw/status`, then `rosbag play --clock`.
3. /int: the ~save service at a third of the epochs (std_srvs/Trigger; the files then hold exactly what was
   saved), SIGINT halfway. /kill: SIGKILL at three quarters. liuw_node: when no odometry has arrived for a few
   seconds, SIGINT (it drains its queue and runs Pipeline::finish(), like `liuw run` at the end of the bag).
4. The recorded odometry must have the same epochs as trajectory.tum and positions within --tolerance.
   Every node's folder must hold the files of `liuw run` in its formats: trajectory.tum and scans.csv a prefix of
   liuw run's (same epochs, positions within --tolerance, scans.csv with t_rel = t - t0), map.pcd whose points
   are all in liuw run's map; after SIGINT and at the end everything up to the stop; after SIGKILL trajectory and
   scans up to the kill, and map.pcd + run_info.json of the last checkpoint, at most CHECKPOINT s of data before
   the last epoch.

Everything runs in a temporary folder that is removed at the end (--keep keeps it); every process is started in
its own process group and the whole group is stopped on exit, on error and on SIGTERM/SIGINT.
Run with /usr/bin/python3 (Debian's rosbag / rospy / std_srvs / numpy).
"""

import argparse
import glob
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ros_test_util import (Processes, config_topics, free_port, log, read_tum, run_checked,  # noqa: E402
                           wait_for)

def compare(tum_rows, odometry, tolerance):
    """Returns a list of failure messages (empty: the trajectories match)."""
    failures = []
    t_run = [r[0] for r in tum_rows]
    t_node = [o[0] for o in odometry]
    if len(t_run) != len(t_node):
        only_run = sorted(set(round(t, 4) for t in t_run) - set(round(t, 4) for t in t_node))
        only_node = sorted(set(round(t, 4) for t in t_node) - set(round(t, 4) for t in t_run))
        failures.append("epoch count differs: liuw run %d, node %d; only in run: %s; only in node: %s"
                        % (len(t_run), len(t_node), only_run[:10], only_node[:10]))
        return failures
    max_dp = 0.0
    for i, (row, odo) in enumerate(zip(tum_rows, odometry)):
        if abs(row[0] - odo[0]) > 1e-4:
            failures.append("epoch %d: time %.6f (run) vs %.6f (node)" % (i, row[0], odo[0]))
            break
        dp = math.sqrt(sum((row[k + 1] - odo[k + 1]) ** 2 for k in range(3)))
        max_dp = max(max_dp, dp)
        if dp > tolerance:
            failures.append("epoch %d (t %.6f): position differs by %.4f m (run %s, node %s)"
                            % (i, row[0], dp, row[1:4], odo[1:4]))
    log("%d epochs compared, max position difference %.6f m (tolerance %.3f m)" % (len(t_run), max_dp, tolerance))
    return failures[:10]


def read_pcd(path):
    """x y z float32 points of a binary PCD as written by liuw (io/src/writers.cpp); checks POINTS against the data."""
    import numpy as np
    with open(path, "rb") as f:
        header = {}
        while True:
            line = f.readline()
            if not line:
                raise RuntimeError("%s: no DATA line" % path)
            words = line.decode("ascii", "replace").split()
            if not words or words[0].startswith("#"):
                continue
            header[words[0]] = words[1:]
            if words[0] == "DATA":
                break
        data = f.read()
    if header.get("FIELDS") != ["x", "y", "z"] or header.get("DATA") != ["binary"]:
        raise RuntimeError("%s: unexpected PCD header %r" % (path, header))
    n = int(header["POINTS"][0])
    if len(data) != 12 * n:
        raise RuntimeError("%s: POINTS %d but %d bytes of data (torn file)" % (path, n, len(data)))
    return np.frombuffer(data, dtype="<f4").reshape(n, 3)


def read_csv_rows(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [line.rstrip("\n").split(",") for line in f if line.strip()]
    return header, rows


def points_within(points, reference, tolerance):
    """How many of `points` have no point of `reference` within `tolerance` (a voxel hash, brute force per cell)."""
    cells = {}
    for p in reference:
        cells.setdefault(tuple(int(math.floor(v / tolerance)) for v in p), []).append(p)
    missing = 0
    for p in points:
        key = [int(math.floor(v / tolerance)) for v in p]
        found = False
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    for q in cells.get((key[0] + dx, key[1] + dy, key[2] + dz), ()):
                        if sum((float(a) - float(b)) ** 2 for a, b in zip(p, q)) <= tolerance ** 2:
                            found = True
                            break
                    if found:
                        break
                if found:
                    break
            if found:
                break
        missing += 0 if found else 1
    return missing


def check_folder(name, folder, run_dir, tum, tolerance, completed, min_fraction, max_fraction):
    """The files a node left in `folder` against `liuw run`'s in run_dir. Returns (failures, info)."""
    failures = []
    for f in ("trajectory.tum", "scans.csv", "map.pcd", "run_info.json"):
        if not os.path.exists(os.path.join(folder, f)):
            failures.append("%s: no %s in %s" % (name, f, folder))
    if failures:
        return failures, {}
    rows = read_tum(os.path.join(folder, "trajectory.tum"))
    if not (min_fraction * len(tum) <= len(rows) <= max_fraction * len(tum)):
        failures.append("%s: %d epochs in trajectory.tum, expected %.0f%% .. %.0f%% of liuw run's %d"
                        % (name, len(rows), 100 * min_fraction, 100 * max_fraction, len(tum)))
    # A prefix of liuw run's trajectory: the same epochs, positions within the tolerance.
    failures += ["%s: trajectory.tum: %s" % (name, f)
                 for f in compare(tum[:len(rows)], [r[:4] for r in rows], tolerance)]
    header, scans = read_csv_rows(os.path.join(folder, "scans.csv"))
    run_header, _ = read_csv_rows(os.path.join(run_dir, "scans.csv"))
    if header != run_header:
        failures.append("%s: scans.csv header differs from liuw run's: %s" % (name, header))
    if len(scans) != len(rows):
        failures.append("%s: %d scans.csv rows for %d trajectory rows" % (name, len(scans), len(rows)))
    with open(os.path.join(folder, "run_info.json")) as f:
        info = json.load(f)
    for key, want in (("source", "ros"), ("completed", completed)):
        if info.get(key) != want:
            failures.append("%s: run_info.json %s = %r, expected %r" % (name, key, info.get(key), want))
    t0 = info.get("t0")
    if not isinstance(t0, (int, float)):
        failures.append("%s: run_info.json has no t0" % name)
    else:
        if abs(t0 - tum[0][0]) > 5.0:
            failures.append("%s: t0 %.6f is not the start of the data (first epoch %.6f)" % (name, t0, tum[0][0]))
        bad = [r for r in scans if abs(float(r[1]) - (float(r[0]) - t0)) > 2e-6]
        if header[:2] != ["t", "t_rel"] or bad:
            failures.append("%s: scans.csv t_rel != t - t0 (t0 %.9f) in %d rows, e.g. %s"
                            % (name, t0, len(bad), bad[:1]))
    points = read_pcd(os.path.join(folder, "map.pcd"))
    if info.get("map_points") != len(points):
        failures.append("%s: map.pcd holds %d points, run_info.json says %r" % (name, len(points), info.get("map_points")))
    reference = read_pcd(os.path.join(run_dir, "map.pcd"))
    missing = points_within(points, reference, 0.02)
    if len(points) == 0 or missing > 0.001 * len(points):
        failures.append("%s: %d of the %d map.pcd points are not in liuw run's map (2 cm)" % (name, missing, len(points)))
    log("%s: %d epochs, %d scans rows, %d map points (liuw run: %d, %d), t_last %.3f s after t0, completed %s"
        % (name, len(rows), len(scans), len(points), len(tum), len(reference),
           (info.get("t_last") or 0) - (t0 or 0), info.get("completed")))
    info["_epochs"] = len(rows)
    info["_last_t"] = rows[-1][0] if rows else None
    return failures, info


class OdometryMonitor:
    """rospy subscriber counting the messages of an odometry topic (the recorder's bag cannot be read while it
    runs). rospy.init_node must have been called."""

    def __init__(self, topic):
        import rospy  # Debian ships no python nav_msgs: count raw messages (rospy.AnyMsg)
        self.count = 0
        self.last_wall = time.monotonic()
        self.lock = threading.Lock()
        self.sub = rospy.Subscriber(topic, rospy.AnyMsg, self._on_odometry, queue_size=1000)

    def _on_odometry(self, _msg):
        with self.lock:
            self.count += 1
            self.last_wall = time.monotonic()

    def snapshot(self):
        with self.lock:
            return self.count, self.last_wall


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--liuw", required=True, help="the liuw executable")
    parser.add_argument("--node", required=True, help="the liuw_node executable")
    parser.add_argument("--scenario", required=True, help="simulator scenario (short)")
    parser.add_argument("--rate", type=float, default=1.0, help="rosbag play rate")
    parser.add_argument("--max-queued-clouds", type=int, default=1000,
                        help="the node's ~max_queued_clouds (large: a slow machine slows the test, drops no scan)")
    parser.add_argument("--tolerance", type=float, default=0.01, help="max position difference [m]")
    parser.add_argument("--idle", type=float, default=4.0, help="seconds without odometry that mean 'done'")
    parser.add_argument("--checkpoint", type=float, default=3.0, help="~checkpoint_period of the SIGKILLed node [s]")
    parser.add_argument("--timeout", type=float, default=400.0, help="overall deadline [s]")
    parser.add_argument("--keep", action="store_true", help="keep the temporary folder")
    args = parser.parse_args()
    t_deadline = time.monotonic() + args.timeout

    def remaining():
        left = t_deadline - time.monotonic()
        if left <= 0:
            raise RuntimeError("overall deadline of %.0f s exceeded" % args.timeout)
        return left

    tmp = tempfile.mkdtemp(prefix="liuw_ros_test_")
    port = free_port()
    env = dict(os.environ)
    env["PATH"] = "/usr/bin:/bin:" + env.get("PATH", "")
    env["ROS_MASTER_URI"] = "http://127.0.0.1:%d" % port
    env["ROS_HOSTNAME"] = "127.0.0.1"
    env.pop("ROS_IP", None)
    env["ROS_HOME"] = os.path.join(tmp, "ros_home")
    env["ROS_LOG_DIR"] = os.path.join(tmp, "ros_log")
    env["PYTHONUNBUFFERED"] = "1"
    os.environ.update({k: env[k] for k in ("ROS_MASTER_URI", "ROS_HOSTNAME", "ROS_HOME", "ROS_LOG_DIR")})
    os.environ.pop("ROS_IP", None)
    procs = Processes(env, tmp)

    def on_signal(signum, _frame):
        raise SystemExit("interrupted by signal %d" % signum)

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    ok = False
    monitor = None
    try:
        # 1. The bag and the reference trajectory.
        sim_dir, run_dir = os.path.join(tmp, "sim"), os.path.join(tmp, "run")
        run_checked([args.liuw, "sim", args.scenario, "--out", sim_dir], env, remaining())
        bag, config = os.path.join(sim_dir, "data.bag"), os.path.join(sim_dir, "config.yaml")
        for path in (bag, config):
            if not os.path.exists(path):
                raise RuntimeError("liuw sim did not write " + path)
        run_checked([args.liuw, "run", bag, "--config", config, "--out", run_dir], env, remaining())
        tum = read_tum(os.path.join(run_dir, "trajectory.tum"))
        log("liuw run: %d epochs in trajectory.tum" % len(tum))
        if not tum:
            raise RuntimeError("liuw run wrote an empty trajectory: nothing to compare")

        # 2. Master, node, recorder, then the player.
        import rosbag
        import rosgraph
        bag_topics = set(rosbag.Bag(bag).get_type_and_topic_info().topics)
        wanted = sorted(t for t in config_topics(config).values() if t in bag_topics)
        log("sensor topics in the bag and the config: %s" % wanted)

        procs.start("master", ["rosmaster", "--core", "-p", str(port)])
        master = rosgraph.Master("/liuw_ros_test", master_uri=env["ROS_MASTER_URI"])
        wait_for("the ROS master on port %d" % port, master.is_online, min(20.0, remaining()))
        master.setParam("/use_sim_time", True)

        common = ["_config:=" + config, "_max_queued_clouds:=%d" % args.max_queued_clouds]
        node = procs.start("node", [args.node, "__name:=liuw_node"] + common)
        int_dir, kill_dir = os.path.join(tmp, "out_int"), os.path.join(tmp, "out_kill")
        node_int = procs.start("node_int", [args.node, "__name:=liuw_node_int", "__ns:=/int", "_publish_tf:=false",
                                            "_output_dir:=" + int_dir, "_checkpoint_period:=0"] + common)
        node_kill = procs.start("node_kill", [args.node, "__name:=liuw_node_kill", "__ns:=/kill",
                                              "_publish_tf:=false", "_output_dir:=" + kill_dir,
                                              "_checkpoint_period:=%g" % args.checkpoint] + common)
        nodes = {"liuw_node": node, "liuw_node_int": node_int, "liuw_node_kill": node_kill}
        record_bag = os.path.join(tmp, "node_odometry.bag")
        recorder = procs.start("record", ["rosbag", "record", "__name:=liuw_record", "-O", record_bag,
                                          "/liuw/odometry", "/liuw/status"])
        import rospy
        rospy.init_node("liuw_test_monitor", anonymous=True, disable_signals=True)
        monitor = OdometryMonitor("/liuw/odometry")
        monitor_int = OdometryMonitor("/int/liuw/odometry")
        monitor_kill = OdometryMonitor("/kill/liuw/odometry")

        def check_alive():
            for name, proc in nodes.items():
                if proc.poll() is not None:
                    raise RuntimeError("%s exited early (%s):\n%s" % (name, proc.returncode, procs.tail(name[5:])))

        def graph_ready():
            check_alive()
            if recorder.poll() is not None:
                raise RuntimeError("rosbag record exited early:\n" + procs.tail("record"))
            _pubs, subs, srvs = master.getSystemState()
            subs = dict((topic, set(nodes)) for topic, nodes in subs)
            srvs = dict(srvs)
            return (all(n in subs.get(t, ()) for t in wanted
                        for n in ("/liuw_node", "/int/liuw_node_int", "/kill/liuw_node_kill"))
                    and "/liuw_record" in subs.get("/liuw/odometry", ())
                    and all(any("/liuw_test_monitor" in n for n in subs.get(t, ()))
                            for t in ("/liuw/odometry", "/int/liuw/odometry", "/kill/liuw/odometry"))
                    and "/int/liuw_node_int/save" in srvs)
        wait_for("the nodes and the recorder to subscribe", graph_ready, min(30.0, remaining()))

        player = procs.start("play", ["rosbag", "play", "--clock", "--delay=2", "--rate=%g" % args.rate, bag])

        # 3. ~save on /int at a third, SIGINT on /int halfway, SIGKILL on /kill at three quarters.
        from std_srvs.srv import Trigger
        wait_for("a third of the epochs on /int", lambda: check_alive() or monitor_int.snapshot()[0] >= len(tum) // 3,
                 remaining())
        response = rospy.ServiceProxy("/int/liuw_node_int/save", Trigger)()
        with open(os.path.join(int_dir, "run_info.json")) as f:
            saved = json.load(f)
        saved_rows = len(read_tum(os.path.join(int_dir, "trajectory.tum")))
        saved_points = len(read_pcd(os.path.join(int_dir, "map.pcd")))
        log("~save: success %s, %r; run_info.json: %s epochs, %s map points (map.pcd %d)"
            % (response.success, response.message, saved.get("epochs"), saved.get("map_points"), saved_points))
        if not response.success or "saved" not in response.message or saved.get("completed") is not False:
            failures_save = ["~save: %r %r, run_info completed %r" % (response.success, response.message,
                                                                       saved.get("completed"))]
        else:
            failures_save = []
        if saved.get("map_points") != saved_points or not (0 < saved.get("epochs", 0) <= saved_rows):
            failures_save.append("~save: run_info.json %s epochs / %s map points, the files %d rows / %d points"
                                 % (saved.get("epochs"), saved.get("map_points"), saved_rows, saved_points))

        wait_for("half of the epochs on /int", lambda: check_alive() or monitor_int.snapshot()[0] >= len(tum) // 2,
                 remaining())
        int_rc = procs.stop(node_int, timeout=min(30.0, remaining()))
        log("SIGINT to liuw_node_int after %d odometry messages: exit %d" % (monitor_int.snapshot()[0], int_rc))
        wait_for("three quarters of the epochs on /kill",
                 lambda: node_kill.poll() is None and monitor_kill.snapshot()[0] >= 3 * len(tum) // 4, remaining())
        os.killpg(node_kill.pid, signal.SIGKILL)
        node_kill.wait()
        log("SIGKILL to liuw_node_kill after %d odometry messages" % monitor_kill.snapshot()[0])

        wait_for("rosbag play to finish", lambda: player.poll() is not None, remaining(), period=0.5)
        if player.returncode != 0:
            raise RuntimeError("rosbag play failed (%d):\n%s" % (player.returncode, procs.tail("play")))

        # Wait until the node is idle, then let it drain and finish() on SIGINT.
        def idle():
            if node.poll() is not None:
                raise RuntimeError("liuw_node died (%s):\n%s" % (node.returncode, procs.tail("node")))
            return time.monotonic() - monitor.snapshot()[1] > args.idle
        wait_for("the node to stop publishing", idle, remaining(), period=0.5)
        log("node idle after %d odometry messages; stopping it" % monitor.snapshot()[0])
        node_rc = procs.stop(node, timeout=min(30.0, remaining()))
        if node_rc != 0 or int_rc != 0:
            raise RuntimeError("liuw_node exited with %d, liuw_node_int with %d:\n%s"
                               % (node_rc, int_rc, procs.tail("node")))
        time.sleep(1.0)
        record_rc = procs.stop(recorder, timeout=min(20.0, remaining()))
        log("node exit %d, recorder exit %d, monitor saw %d odometry messages"
            % (node_rc, record_rc, monitor.snapshot()[0]))
        wait_for("the recorded bag", lambda: os.path.exists(record_bag), min(10.0, remaining()))

        # 4. Compare.
        odometry, statuses = [], []
        with rosbag.Bag(record_bag) as recorded:
            for topic, msg, _t in recorded.read_messages(topics=["/liuw/odometry", "/liuw/status"]):
                if topic == "/liuw/odometry":
                    if msg.header.frame_id != "map" or msg.child_frame_id != "body":
                        raise RuntimeError("odometry frames %r -> %r, expected map -> body"
                                           % (msg.header.frame_id, msg.child_frame_id))
                    p = msg.pose.pose.position
                    odometry.append([msg.header.stamp.to_sec(), p.x, p.y, p.z])
                else:
                    statuses.append({kv.key: kv.value for kv in msg.status[0].values})
        odometry.sort(key=lambda o: o[0])
        log("recorded %d odometry and %d status messages" % (len(odometry), len(statuses)))
        failures = compare(tum, odometry, args.tolerance)
        if len(statuses) != len(odometry):
            failures.append("%d status messages for %d odometry messages" % (len(statuses), len(odometry)))
        for key in ("mode", "sigma_p_max", "sigma_r_max", "degenerate", "matched", "ms_total",
                    "uwb_ranges_rejected", "uwb_positions_rejected", "clouds_dropped"):
            if statuses and key not in statuses[-1]:
                failures.append("status lacks the key %r" % key)
        if statuses and statuses[-1].get("clouds_dropped") != "0":
            failures.append("the node dropped %s clouds" % statuses[-1].get("clouds_dropped"))

        # 5. The folders the nodes left.
        failures += failures_save
        default_dirs = glob.glob(os.path.join(env["ROS_HOME"], "liuw", "*"))
        if len(default_dirs) != 1:
            failures.append("liuw_node: expected one folder in $ROS_HOME/liuw, found %s" % default_dirs)
        else:
            more, _info = check_folder("liuw_node (end of the bag)", default_dirs[0], run_dir, tum, args.tolerance,
                                       True, 1.0, 1.0)
            failures += more
        more, _info = check_folder("liuw_node_int (SIGINT)", int_dir, run_dir, tum, args.tolerance, True, 0.4, 0.8)
        failures += more
        more, info = check_folder("liuw_node_kill (SIGKILL)", kill_dir, run_dir, tum, args.tolerance, False,
                                  0.6, 0.95)
        failures += more
        if info.get("_last_t") is not None and isinstance(info.get("t_last"), (int, float)):
            lost = info["_last_t"] - info["t_last"]
            log("SIGKILL: map.pcd and run_info.json of the checkpoint %.2f s of data before the last epoch "
                "(~checkpoint_period %g s)" % (lost, args.checkpoint))
            if not (0.0 <= lost <= args.checkpoint + 0.1 + 1e-6):
                failures.append("SIGKILL lost %.2f s of map (last checkpoint at %.3f, last epoch %.3f), more than "
                                "~checkpoint_period %g s" % (lost, info["t_last"], info["_last_t"], args.checkpoint))
        node_log = procs.tail("node", 100000)
        for pattern in ("first message at t0 = ", "times in this log are seconds after t0",
                        "mode LIU from t = "):
            if pattern not in node_log:
                failures.append("node log lacks %r" % pattern)
        if failures:
            raise RuntimeError("node vs liuw run:\n  " + "\n  ".join(failures))
        ok = True
        log("PASS")
    except (RuntimeError, subprocess.TimeoutExpired) as e:
        log("FAIL: %s" % e)
        for name in ("node", "node_int", "node_kill", "play", "record"):
            text = procs.tail(name, 15)
            if text:
                log("--- last lines of %s.log ---\n%s" % (name, text))
    finally:
        if monitor is not None:
            import rospy
            rospy.signal_shutdown("test done")
        procs.stop_all()
        if args.keep:
            log("kept " + tmp)
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
