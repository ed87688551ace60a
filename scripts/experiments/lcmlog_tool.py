#!/usr/bin/env python3
"""Small LCM-log helpers for scripts/experiments.sh (Python 3 stdlib only).

  lcmlog_tool.py first-pose LOG [CHANNEL]    first pose_t of CHANNEL (GROUND_TRUTH) as
                                             x,y,z,roll,pitch,yaw (m, rad, Z-Y-X Euler angles),
                                             the form of hmcl-localize --initial-pose
  lcmlog_tool.py drop IN OUT CHANNEL...      copy IN to OUT without the events of CHANNELs
                                             (laser runs do not need the 85 MB of DEPTH_POINTS)
  lcmlog_tool.py count LOG CHANNEL           number of events on CHANNEL (scripts/soak.sh)

The LCM log format: each event is a big-endian header (sync word 0xEDA1DA01, event number,
timestamp, channel length, data length), the channel name and the data. pose_t data is its 8-byte
type fingerprint followed by utime, pos[3], vel[3], orientation[4] (w, x, y, z), ...
"""
import math
import struct
import sys

SYNC = 0xEDA1DA01
HEADER = struct.Struct(">IqqII")


def events(path):
    with open(path, "rb") as f:
        while True:
            header = f.read(HEADER.size)
            if not header:
                return
            if len(header) < HEADER.size:
                raise SystemExit(f"lcmlog_tool: {path}: truncated event header")
            sync, number, utime, channel_len, data_len = HEADER.unpack(header)
            if sync != SYNC:
                raise SystemExit(f"lcmlog_tool: {path}: bad sync word at byte {f.tell() - HEADER.size}")
            channel = f.read(channel_len)
            data = f.read(data_len)
            yield header, number, utime, channel, data


def euler_zyx(w, x, y, z):
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def first_pose(path, channel="GROUND_TRUTH"):
    wanted = channel.encode()
    for _, _, _, name, data in events(path):
        if name == wanted:
            values = struct.unpack_from(">q3d3d4d", data, 8)
            return values[1:4], values[7:11]
    raise SystemExit(f"lcmlog_tool: no {channel} message in {path}")


def drop(path_in, path_out, channels):
    unwanted = {c.encode() for c in channels}
    number = 0
    with open(path_out, "wb") as out:
        for _, _, utime, name, data in events(path_in):
            if name in unwanted:
                continue
            out.write(HEADER.pack(SYNC, number, utime, len(name), len(data)) + name + data)
            number += 1


def main():
    args = sys.argv[1:]
    if len(args) in (2, 3) and args[0] == "first-pose":
        pos, quat = first_pose(*args[1:])
        print(",".join(f"{v:.6f}" for v in (*pos, *euler_zyx(*quat))))
    elif len(args) >= 4 and args[0] == "drop":
        drop(args[1], args[2], args[3:])
    elif len(args) == 3 and args[0] == "count":
        print(sum(1 for _, _, _, name, _ in events(args[1]) if name == args[2].encode()))
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main()
