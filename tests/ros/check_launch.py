#!/usr/bin/python3
"""Parses launch/mapping.launch and launch/play_bag.launch with roslaunch's own loader (no master, no nodes) and
checks the node, its ~config parameter, use_sim_time and the player's --clock. Usage: check_launch.py SOURCE_DIR"""

import os
import sys
import tempfile


def load(launch_file, argv):
    import roslaunch.config
    return roslaunch.config.load_config_default([(launch_file, argv)], None, verbose=False)


def main():
    source_dir = os.path.abspath(sys.argv[1])
    home = tempfile.mkdtemp(prefix="liuw_launch_test_")
    os.environ["ROS_PACKAGE_PATH"] = source_dir  # package.xml at the root: `$(find liuw)` resolves here
    os.environ["ROS_HOME"] = home
    failures = []

    def check(condition, message):
        if not condition:
            failures.append(message)

    try:
        mapping = load(os.path.join(source_dir, "launch", "mapping.launch"), ["config:=/data/cfg.yaml", "rviz:=true"])
        nodes = {(n.package, n.type): n for n in mapping.nodes}
        check(("liuw", "liuw_node") in nodes, "mapping.launch: no liuw/liuw_node (%s)" % list(nodes))
        check(("rviz", "rviz") in nodes, "mapping.launch rviz:=true: no rviz node")
        if ("rviz", "rviz") in nodes:
            check(nodes[("rviz", "rviz")].args.endswith(os.path.join(source_dir, "rviz", "liuw.rviz")),
                  "rviz args: " + nodes[("rviz", "rviz")].args)
        check(mapping.params.get("/liuw_node/config") is not None
              and mapping.params["/liuw_node/config"].value == "/data/cfg.yaml", "mapping.launch: ~config not set")
        check(mapping.params["/use_sim_time"].value is False, "mapping.launch: use_sim_time should default false")
        check(mapping.params["/liuw_node/output_dir"].value == "", "mapping.launch: ~output_dir should default empty")
        check(float(mapping.params["/liuw_node/checkpoint_period"].value) == 10.0,
              "mapping.launch: ~checkpoint_period should default to 10 s")

        play = load(os.path.join(source_dir, "launch", "play_bag.launch"),
                    ["config:=/data/cfg.yaml", "bag:=/data/x.bag", "rviz:=false", "output_dir:=/data/run1"])
        nodes = {(n.package, n.type): n for n in play.nodes}
        check(("liuw", "liuw_node") in nodes, "play_bag.launch: no liuw/liuw_node")
        check(("rviz", "rviz") not in nodes, "play_bag.launch rviz:=false still starts rviz")
        player = nodes.get(("rosbag", "play"))
        check(player is not None and "--clock" in player.args and "/data/x.bag" in player.args,
              "play_bag.launch: rosbag play --clock BAG missing (%s)" % (player.args if player else None))
        check(play.params["/use_sim_time"].value is True, "play_bag.launch: use_sim_time must be true")
        check(play.params["/liuw_node/output_dir"].value == "/data/run1", "play_bag.launch: output_dir not passed on")
    finally:
        import shutil
        shutil.rmtree(home, ignore_errors=True)
    for f in failures:
        print("FAIL: " + f)
    print("launch files: %s" % ("PASS" if not failures else "%d failures" % len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
