#!/usr/bin/python3
"""Plot one simulated (or real) LiDAR sweep from a ROS1 bag: bird's-eye and side view, coloured by intensity.

Usage: /usr/bin/python3 scripts/plot_scan.py DIR/data.bag --time 120 --out docs/images/sim_scan.png
Reads sensor_msgs/PointCloud2 with x, y, z, intensity (any layout: fields are decoded by name).
--time is seconds after the bag's start; the sweep whose header stamp is nearest is drawn.
"""
import argparse
import sys

import numpy as np

DTYPES = {1: 'i1', 2: 'u1', 3: 'i2', 4: 'u2', 5: 'i4', 6: 'u4', 7: 'f4', 8: 'f8'}


def cloud_to_array(msg):
    names = [f.name for f in msg.fields]
    for need in ('x', 'y', 'z'):
        if need not in names:
            raise ValueError('PointCloud2 has no field %r (fields: %s)' % (need, names))
    dtype = np.dtype({'names': names,
                      'formats': [('>' if msg.is_bigendian else '<') + DTYPES[f.datatype] for f in msg.fields],
                      'offsets': [f.offset for f in msg.fields], 'itemsize': msg.point_step})
    pts = np.frombuffer(msg.data, dtype=dtype, count=msg.width * msg.height)
    inten = pts['intensity'].astype(float) if 'intensity' in names else np.zeros(len(pts))
    return np.stack([pts['x'], pts['y'], pts['z']], axis=1).astype(float), inten


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('bag')
    ap.add_argument('--topic', default=None, help='PointCloud2 topic (default: /rslidar_points or /velodyne_points)')
    ap.add_argument('--time', type=float, default=0.0, help='seconds after the bag start')
    ap.add_argument('--out', default='sim_scan.png')
    ap.add_argument('--range', type=float, default=40.0, help='half width of the bird\'s-eye view [m]')
    args = ap.parse_args()
    try:
        import rosbag
        import matplotlib
        matplotlib.use('Agg')
        import matplotlib.pyplot as plt
    except ImportError as e:
        sys.exit('plot_scan.py: %s (run with /usr/bin/python3, Debian python3-rosbag and python3-matplotlib)' % e)
    try:
        bag = rosbag.Bag(args.bag)
    except Exception as e:  # rosbag raises several types
        sys.exit('plot_scan.py: cannot open %s: %s' % (args.bag, e))
    topics = bag.get_type_and_topic_info().topics
    topic = args.topic or next((t for t in ('/rslidar_points', '/velodyne_points') if t in topics), None)
    if topic is None or topic not in topics:
        sys.exit('plot_scan.py: %s has no PointCloud2 topic %s' % (args.bag, args.topic or ''))
    t_want = bag.get_start_time() + args.time
    best = None
    for _, msg, t in bag.read_messages(topics=[topic]):
        if best is None or abs(t.to_sec() - t_want) < abs(best[1] - t_want):
            best = (msg, t.to_sec())
        if t.to_sec() > t_want + 1.0:
            break
    if best is None:
        sys.exit('plot_scan.py: no message on %s' % topic)
    msg, stamp = best
    xyz, inten = cloud_to_array(msg)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(11, 8.5), gridspec_kw={'height_ratios': [2.2, 1]})
    order = np.argsort(inten)
    sc = ax1.scatter(xyz[order, 0], xyz[order, 1], c=inten[order], s=0.3, cmap='viridis', vmin=0,
                     vmax=max(30.0, np.percentile(inten, 99)))
    ax1.set_aspect('equal')
    r = args.range
    ax1.set_xlim(-r, r)
    ax1.set_ylim(-0.5 * r, 0.5 * r)
    ax1.set_xlabel('x_L [m]')
    ax1.set_ylabel('y_L [m]')
    ax1.set_title("%s  t = %.1f s  (%d points)  bird's-eye view" % (topic, stamp - bag.get_start_time(), len(xyz)))
    fig.colorbar(sc, ax=ax1, label='intensity', fraction=0.03)
    side = np.abs(xyz[:, 1]) < 1.0
    ax2.scatter(xyz[side, 0], xyz[side, 2], c=inten[side], s=0.5, cmap='viridis', vmin=0,
                vmax=max(30.0, np.percentile(inten, 99)))
    ax2.set_aspect('equal')
    ax2.set_xlim(-r, r)
    ax2.set_xlabel('x_L [m]')
    ax2.set_ylabel('z_L [m]')
    ax2.set_title('side view (|y_L| < 1 m)')
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print('plot_scan.py: wrote %s (sweep at %.3f s, %d points)' % (args.out, stamp, len(xyz)))


if __name__ == '__main__':
    main()
