#!/usr/bin/env python3
"""A minimal receiver of vantage-run's pose stream (docs/field-runtime.md, "Pose lines"):
one line per UDP datagram,

  t_ns qw qx qy qz sensor_t_ns landmarks_used since_update_s correction_deg faults

printed as Euler angles (docs/conventions.md). What a renderer does with each pose: take
R_VW (world to camera) as the rotation of its view matrix.

  pose_receiver.py [--port 5556] [--seconds S] [--every N]
"""
import argparse
import math
import socket
import sys
import time


def azimuth_pitch_roll(w, x, y, z):
    r01, r11 = 2 * (x * y - w * z), 1 - 2 * (x * x + z * z)
    r20, r21, r22 = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)
    deg = math.degrees
    return deg(math.atan2(r20, r22)), deg(math.asin(max(-1.0, min(1.0, -r21)))), deg(math.atan2(r01, r11))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--port", type=int, default=5556)
    parser.add_argument("--bind", default="127.0.0.1")
    parser.add_argument("--seconds", type=float, default=0, help="stop after this long (0: never)")
    parser.add_argument("--every", type=int, default=25, help="print one pose in this many")
    args = parser.parse_args()
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind((args.bind, args.port))
    sock.settimeout(0.2)
    end = time.monotonic() + args.seconds if args.seconds > 0 else None
    received, faults_seen = 0, set()
    while end is None or time.monotonic() < end:
        try:
            data, _ = sock.recvfrom(65536)
        except socket.timeout:
            continue
        for line in data.decode().splitlines():
            f = line.split()
            if len(f) != 10:
                print("not a pose line: %r" % line, file=sys.stderr)
                continue
            received += 1
            faults_seen.add(f[9])
            if received % args.every == 1:
                az, pitch, roll = azimuth_pitch_roll(*map(float, f[1:5]))
                print("t_ns %s  azimuth %8.3f pitch %7.3f roll %7.3f deg  landmarks %s  update %s s ago  "
                      "correction %s deg  %s" % (f[0], az, pitch, roll, f[6], f[7], f[8], f[9]), flush=True)
    print("%d poses received; status seen: %s" % (received, ", ".join(sorted(faults_seen)) or "none"))
    return 0 if received > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
