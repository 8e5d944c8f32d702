#!/usr/bin/env python3
"""The baseline of learn/benches/rosbag.rs: the Python `rosbags` reader (pip install rosbags)
decoding the same messages of the same files as trp's reader: every message of the types trp
reads (LaserScan, Odometry, Twist, TwistStamped, TFMessage), deserialised.

Usage: rosbag.py BAG...   prints one line per bag: path, messages decoded, best of 5 runs in
seconds, messages per second.
"""

import sys
import time
from pathlib import Path

from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

TYPES = {
    "sensor_msgs/msg/LaserScan",
    "nav_msgs/msg/Odometry",
    "geometry_msgs/msg/Twist",
    "geometry_msgs/msg/TwistStamped",
    "tf2_msgs/msg/TFMessage",
}


def decode_all(path):
    n = 0
    with AnyReader([Path(path)], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        conns = [c for c in reader.connections if c.msgtype in TYPES]
        for c, _, raw in reader.messages(connections=conns):
            reader.deserialize(raw, c.msgtype)
            n += 1
    return n


def main():
    for path in sys.argv[1:]:
        best = float("inf")
        n = 0
        for _ in range(5):
            t = time.perf_counter()
            n = decode_all(path)
            best = min(best, time.perf_counter() - t)
        print(f"{path}\t{n}\t{best:.4f}\t{n / best:.0f}")


if __name__ == "__main__":
    main()
