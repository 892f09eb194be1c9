#!/usr/bin/python3
"""What the ROS integration tests share (node_bag_replay.py, rviz_screenshot.py): processes in their own process
groups that are stopped with the test, a free port, waiting, and readers of liuw's files. Debian's python3."""

import ctypes
import os
import signal
import socket
import subprocess
import time

PR_SET_PDEATHSIG = 1


def log(message):
    print("[ros_test] " + message, flush=True)


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _child_setup():
    """In the child: own process group, and SIGTERM when the test process dies (even by SIGKILL)."""
    os.setsid()
    signal.signal(signal.SIGINT, signal.SIG_DFL)  # stop() relies on SIGINT even if our parent ignored it
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    except OSError:
        pass


class Processes:
    """Processes started by the test; stop_all() interrupts each process group, then kills what is left."""

    def __init__(self, env, log_dir):
        self.env = env
        self.log_dir = log_dir
        self.procs = []  # (name, Popen, log file)

    def start(self, name, cmd):
        log_path = os.path.join(self.log_dir, name + ".log")
        out = open(log_path, "w")
        log("start %s: %s" % (name, " ".join(cmd)))
        proc = subprocess.Popen(cmd, env=self.env, stdout=out, stderr=subprocess.STDOUT,
                                preexec_fn=_child_setup)
        self.procs.append((name, proc, out))
        return proc

    def stop(self, proc, timeout=15.0):
        """SIGINT to the process group, SIGKILL after timeout; returns the exit code.

        The whole group gets the time, not only the leader: `rosbag record` is a Python wrapper that exits at once
        on SIGINT while its child, the C++ recorder, is still closing the bag (renaming .bag.active to .bag)."""
        deadline = time.monotonic() + timeout
        if proc.poll() is None:
            self._signal_group(proc, signal.SIGINT)
            try:
                proc.wait(timeout)
            except subprocess.TimeoutExpired:
                log("pid %d ignored SIGINT for %.0f s: killing its group" % (proc.pid, timeout))
        while self._group_alive(proc) and time.monotonic() < deadline:
            time.sleep(0.1)
        if self._group_alive(proc):
            log("process group %d still alive %.0f s after SIGINT: killing it" % (proc.pid, timeout))
        self._signal_group(proc, signal.SIGKILL)  # leftovers of the group, if any
        return proc.wait()

    @staticmethod
    def _group_alive(proc):
        try:
            os.killpg(proc.pid, 0)
            return True
        except (ProcessLookupError, PermissionError):
            return False

    @staticmethod
    def _signal_group(proc, sig):
        try:
            os.killpg(proc.pid, sig)
        except (ProcessLookupError, PermissionError):
            pass

    def stop_all(self):
        for name, proc, out in reversed(self.procs):
            self.stop(proc, timeout=10.0)
            out.close()
        self.procs = []

    def tail(self, name, lines=30):
        path = os.path.join(self.log_dir, name + ".log")
        if not os.path.exists(path):
            return ""
        with open(path, errors="replace") as f:
            return "".join(f.readlines()[-lines:])


def run_checked(cmd, env, timeout):
    log("run: " + " ".join(cmd))
    result = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout,
                            universal_newlines=True)
    if result.returncode != 0:
        raise RuntimeError("%s failed (exit %d):\n%s" % (cmd[0:2], result.returncode, result.stdout[-4000:]))
    return result.stdout


def wait_for(what, predicate, timeout, period=0.2):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(period)
    raise RuntimeError("timed out after %.0f s waiting for %s" % (timeout, what))


def read_tum(path):
    rows = []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            values = [float(v) for v in line.split()]
            if len(values) != 8:
                raise RuntimeError("%s: expected 8 columns, got %r" % (path, line))
            rows.append(values)
    return rows


def config_topics(config_path):
    """The sensor topics the node subscribes to (the config's topics section, core defaults otherwise)."""
    import yaml
    topics = {"imu": "/imu/data", "lidar": "/rslidar_points", "wheel": "/odom", "uwb_range": "/uwb/range",
              "uwb_position": "/uwb/position"}
    with open(config_path) as f:
        config = yaml.safe_load(f) or {}
    topics.update(config.get("topics") or {})
    return {k: v for k, v in topics.items() if v}


