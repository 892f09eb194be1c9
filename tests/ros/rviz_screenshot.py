#!/usr/bin/python3
"""rviz for real: rviz/liuw.rviz opened in rviz under a virtual X server, showing liuw_node's map and path.

1. A bag: `liuw sim SCENARIO` (or --bag BAG with --config).
2. A ROS master on a free loopback port, /use_sim_time true, Xvfb on a free display (-displayfd), liuw_node,
   and `rviz -d rviz/liuw.rviz` on that display; wait until rviz has subscribed to /liuw/map and /liuw/path.
3. A screenshot before any data (ImageMagick's `import -window root`): the colours of the map cloud and of the
   path, as configured in liuw.rviz, must be (nearly) absent.
4. `rosbag play --clock` of the first --duration seconds, a few seconds for rviz to draw, a screenshot: both
   colours must cover at least --min-map-pixels / --min-path-pixels pixels of the 3D view.
--out FILE keeps the second screenshot (docs/images/rviz.png is made this way, see docs/ros.md).

Software OpenGL (Mesa llvmpipe) is enough; everything runs in a temporary folder removed at the end (--keep keeps
it with every process's log). Run with /usr/bin/python3 (Debian's rospy, yaml, PIL).
"""

import argparse
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ros_test_util import Processes, config_topics, free_port, log, run_checked, wait_for  # noqa: E402


def display_colours(rviz_config):
    """{topic: (r, g, b)} of the FlatColor PointCloud2 and Path displays of an rviz config."""
    import yaml
    with open(rviz_config) as f:
        config = yaml.safe_load(f)
    colours = {}
    for display in config["Visualization Manager"]["Displays"]:
        flat_cloud = display.get("Class") == "rviz/PointCloud2" and display.get("Color Transformer") == "FlatColor"
        if (flat_cloud or display.get("Class") == "rviz/Path") and display.get("Enabled", True):
            colours[display["Topic"]] = tuple(int(v) for v in str(display["Color"]).split(";"))
    return colours


def count_colour(image_path, colour, tolerance):
    """Pixels of the screenshot within `tolerance` (per channel) of `colour`."""
    import numpy as np
    from PIL import Image
    pixels = np.asarray(Image.open(image_path).convert("RGB"), dtype=np.int16)
    return int(np.all(np.abs(pixels - np.array(colour, dtype=np.int16)) <= tolerance, axis=2).sum())


def screenshot(display, path, env):
    run_checked(["import", "-display", display, "-window", "root", path], env, 30.0)
    if not os.path.exists(path):
        raise RuntimeError("import did not write " + path)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--liuw", required=True, help="the liuw executable")
    parser.add_argument("--node", required=True, help="the liuw_node executable")
    parser.add_argument("--rviz-config", required=True, help="rviz/liuw.rviz")
    parser.add_argument("--scenario", help="simulator scenario (short); or --bag and --config")
    parser.add_argument("--bag", help="an existing bag instead of simulating one")
    parser.add_argument("--config", help="its config (default: config.yaml next to the bag)")
    parser.add_argument("--duration", type=float, default=12.0, help="seconds of the bag to play")
    parser.add_argument("--start", type=float, default=0.0, help="rosbag play --start")
    parser.add_argument("--rate", type=float, default=1.0, help="rosbag play rate")
    parser.add_argument("--settle", type=float, default=5.0, help="seconds for rviz to draw after the playback")
    parser.add_argument("--size", default="1400x900", help="virtual screen size (rviz.rviz's window is 1400x900)")
    parser.add_argument("--tolerance", type=int, default=6, help="colour tolerance per channel")
    parser.add_argument("--min-map-pixels", type=int, default=2000)
    parser.add_argument("--min-path-pixels", type=int, default=40)
    parser.add_argument("--out", help="keep the screenshot with data here (PNG)")
    parser.add_argument("--timeout", type=float, default=300.0, help="overall deadline [s]")
    parser.add_argument("--keep", action="store_true", help="keep the temporary folder")
    args = parser.parse_args()
    if not args.bag and not args.scenario:
        parser.error("give --scenario or --bag")
    t_deadline = time.monotonic() + args.timeout

    def remaining():
        left = t_deadline - time.monotonic()
        if left <= 0:
            raise RuntimeError("overall deadline of %.0f s exceeded" % args.timeout)
        return left

    colours = display_colours(args.rviz_config)
    for topic in ("/liuw/map", "/liuw/path"):
        if topic not in colours:
            log("FAIL: %s has no enabled FlatColor display of %s: %s" % (args.rviz_config, topic, colours))
            return 1
    log("configured colours: map %s, path %s" % (colours["/liuw/map"], colours["/liuw/path"]))

    tmp = tempfile.mkdtemp(prefix="liuw_rviz_test_")
    port = free_port()
    env = dict(os.environ)
    env["PATH"] = "/usr/bin:/bin:" + env.get("PATH", "")
    env["ROS_MASTER_URI"] = "http://127.0.0.1:%d" % port
    env["ROS_HOSTNAME"] = "127.0.0.1"
    env.pop("ROS_IP", None)
    env["ROS_HOME"] = os.path.join(tmp, "ros_home")
    env["ROS_LOG_DIR"] = os.path.join(tmp, "ros_log")
    env["XDG_RUNTIME_DIR"] = tmp  # Qt wants one; none exists in CI
    env["LIBGL_ALWAYS_SOFTWARE"] = "1"
    procs = Processes(env, tmp)

    def on_signal(signum, _frame):
        raise SystemExit("interrupted by signal %d" % signum)

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    ok = False
    try:
        if args.bag:
            bag = args.bag
            config = args.config or os.path.join(os.path.dirname(os.path.abspath(bag)), "config.yaml")
        else:
            sim_dir = os.path.join(tmp, "sim")
            run_checked([args.liuw, "sim", args.scenario, "--out", sim_dir, "--quiet"], env, remaining())
            bag, config = os.path.join(sim_dir, "data.bag"), os.path.join(sim_dir, "config.yaml")

        # A virtual X server on a display it picks itself (-displayfd writes the number to a pipe).
        read_fd, write_fd = os.pipe()
        log_path = os.path.join(tmp, "xvfb.log")
        xvfb_log = open(log_path, "w")
        xvfb = subprocess.Popen(["Xvfb", "-displayfd", str(write_fd), "-screen", "0", args.size + "x24", "-nolisten",
                                 "tcp"], env=env, stdout=xvfb_log, stderr=subprocess.STDOUT, pass_fds=(write_fd,),
                                preexec_fn=os.setsid)
        procs.procs.append(("xvfb", xvfb, xvfb_log))
        os.close(write_fd)
        number = b""
        deadline = time.monotonic() + 20.0
        while not number.endswith(b"\n") and time.monotonic() < deadline:
            chunk = os.read(read_fd, 16)
            if not chunk:
                break
            number += chunk
        os.close(read_fd)
        if not number.strip().isdigit():
            raise RuntimeError("Xvfb did not start:\n" + open(log_path).read())
        display = ":" + number.strip().decode()
        env["DISPLAY"] = display
        log("Xvfb on display %s (%s)" % (display, args.size))

        import rosgraph
        procs.start("master", ["rosmaster", "--core", "-p", str(port)])
        master = rosgraph.Master("/liuw_rviz_test", master_uri=env["ROS_MASTER_URI"])
        wait_for("the ROS master on port %d" % port, master.is_online, min(20.0, remaining()))
        master.setParam("/use_sim_time", True)
        node = procs.start("node", [args.node, "__name:=liuw_node", "_config:=" + config, "_max_queued_clouds:=1000",
                                    "_output_dir:=" + os.path.join(tmp, "out")])
        rviz = procs.start("rviz", ["rviz", "-d", os.path.abspath(args.rviz_config)])
        wanted = [t for t in config_topics(config).values()]

        def ready():
            for name, proc in (("node", node), ("rviz", rviz)):
                if proc.poll() is not None:
                    raise RuntimeError("%s exited (%s):\n%s" % (name, proc.returncode, procs.tail(name)))
            _pubs, subs, _srvs = master.getSystemState()
            subs = dict((topic, set(nodes)) for topic, nodes in subs)
            rviz_subs = [t for t, n in subs.items() if any("rviz" in x for x in n)]
            return ("/liuw/map" in rviz_subs and "/liuw/path" in rviz_subs
                    and any("/liuw_node" in subs.get(t, ()) for t in wanted))
        wait_for("rviz and the node to subscribe", ready, min(90.0, remaining()))
        time.sleep(3.0)  # rviz's first frames
        before = os.path.join(tmp, "before.png")
        screenshot(display, before, env)
        counts_before = {t: count_colour(before, c, args.tolerance) for t, c in colours.items()}
        log("before the data: pixels of the map colour %d, of the path colour %d"
            % (counts_before["/liuw/map"], counts_before["/liuw/path"]))

        play = ["rosbag", "play", "--clock", "--delay=2", "--rate=%g" % args.rate, "--duration=%g" % args.duration]
        if args.start > 0:
            play.append("--start=%g" % args.start)
        player = procs.start("play", play + [bag])
        wait_for("rosbag play to finish", lambda: player.poll() is not None, remaining(), period=0.5)
        if player.returncode != 0:
            raise RuntimeError("rosbag play failed (%d):\n%s" % (player.returncode, procs.tail("play")))
        time.sleep(args.settle)
        after = os.path.join(tmp, "after.png")
        screenshot(display, after, env)
        counts = {t: count_colour(after, c, args.tolerance) for t, c in colours.items()}
        log("with the data: pixels of the map colour %d (min %d), of the path colour %d (min %d)"
            % (counts["/liuw/map"], args.min_map_pixels, counts["/liuw/path"], args.min_path_pixels))
        if args.out:
            shutil.copyfile(after, args.out)
            log("screenshot in " + args.out)
        failures = []
        for topic, minimum in (("/liuw/map", args.min_map_pixels), ("/liuw/path", args.min_path_pixels)):
            if counts[topic] < minimum:
                failures.append("%s: %d pixels of its colour %s, expected at least %d"
                                % (topic, counts[topic], colours[topic], minimum))
            if counts_before[topic] > minimum // 10:
                failures.append("%s: its colour %s already covers %d pixels before any data (not distinctive)"
                                % (topic, colours[topic], counts_before[topic]))
        if failures:
            raise RuntimeError("\n  ".join(failures))
        ok = True
        log("PASS")
    except (RuntimeError, subprocess.TimeoutExpired) as e:
        log("FAIL: %s" % e)
        for name in ("node", "rviz", "play"):
            text = procs.tail(name, 20)
            if text:
                log("--- last lines of %s.log ---\n%s" % (name, text))
    finally:
        procs.stop_all()
        if args.keep:
            log("kept " + tmp)
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
