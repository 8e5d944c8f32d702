#!/usr/bin/env python3
"""Write tests/data/rosbag-golden.json from the real bags, read by an independent reader.

The Python `rosbags` package (pip install rosbags; made with 0.11.9) reads every bag in
../shared/data/rosbags (or $TRP_REAL_DATA/rosbags); for each we record the message count per
topic, the first and last /scan message (stamp, geometry, every range), and every /odom pose
(stamp, position, orientation quaternion). tests/rosbag.rs checks trp's readers against these
values to the float: every float is written as the string Python's repr gives it (the
shortest text that reads back as the same double; "inf" for a missing return), so that no
JSON parser's rounding stands between the two readers.

Usage: python3 tests/data/rosbag-golden.py > tests/data/rosbag-golden.json
"""

import json
import os
import sys
from pathlib import Path

from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

BAGS = [
    "ros2/obstacle-avoider",
    "ros2/obstacle-avoider-mcap",
    "ros2/person_follower",
    "ros2/drive_square",
    "ros1/person_follower_demo.bag",
    "ros1/test_drive.bag",
]


def num(x):
    return repr(float(x))


def stamp(header):
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def scan(msg):
    return {
        "stamp": stamp(msg.header),
        "frame_id": msg.header.frame_id,
        "angle_min": num(msg.angle_min),
        "angle_max": num(msg.angle_max),
        "angle_increment": num(msg.angle_increment),
        "range_min": num(msg.range_min),
        "range_max": num(msg.range_max),
        "ranges": [num(r) for r in msg.ranges],
    }


def main():
    root = Path(os.environ.get("TRP_REAL_DATA", Path(__file__).resolve().parents[3] / "shared" / "data"))
    out = {}
    for rel in BAGS:
        path = root / "rosbags" / rel
        store = get_typestore(Stores.ROS2_HUMBLE)
        with AnyReader([path], default_typestore=store) as reader:
            counts = {}
            for c in reader.connections:
                counts[c.topic] = counts.get(c.topic, 0) + c.msgcount
            scans = [c for c in reader.connections if c.topic == "/scan"]
            first = last = None
            for c, _, raw in reader.messages(connections=scans):
                msg = reader.deserialize(raw, c.msgtype)
                if first is None:
                    first = scan(msg)
                last = msg
            odoms = [c for c in reader.connections if c.topic == "/odom"]
            poses = []
            for c, _, raw in reader.messages(connections=odoms):
                m = reader.deserialize(raw, c.msgtype)
                p, q = m.pose.pose.position, m.pose.pose.orientation
                poses.append([stamp(m.header)] + [num(v) for v in (p.x, p.y, p.z, q.x, q.y, q.z, q.w)])
        out[rel] = {
            "counts": dict(sorted(counts.items())),
            "first_scan": first,
            "last_scan": scan(last),
            "odom": poses,
        }
    json.dump(out, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
