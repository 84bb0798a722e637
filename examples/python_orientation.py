#!/usr/bin/env python3
"""A Python application on the installed field runtime, through its C interface and ctypes
(core/capi/vantage_runtime.h): opens a site, feeds a recording's sensor samples and frames
in time order, prints the corrected orientation twice a second and the status at the end.
Nothing but the standard library: the recording's PNG frames are decoded here.

  python_orientation.py [--lib LIBRARY] [--write-gray FILE] SITE RECORDING

The recording must store its frames as PNG (vantage-sim's default). --write-gray also writes
them as raw 8-bit grey, one after the other, for c_orientation.c.
"""
import argparse
import csv
import ctypes
import ctypes.util
import itertools
import json
import math
import os
import struct
import sys
import zlib


class Status(ctypes.Structure):
    """vantage_status, field for field."""
    _fields_ = [
        ("landmarks_enabled", ctypes.c_int32),
        ("landmarks_visible", ctypes.c_int32),
        ("landmarks_used", ctypes.c_int32),
        ("seconds_since_update", ctypes.c_double),
        ("correction_deg", ctypes.c_double),
        ("correction_azimuth_deg", ctypes.c_double),
        ("correction_pitch_deg", ctypes.c_double),
        ("correction_roll_deg", ctypes.c_double),
        ("samples", ctypes.c_int64),
        ("samples_refused", ctypes.c_int64),
        ("frames", ctypes.c_int64),
        ("frames_refused", ctypes.c_int64),
        ("frames_processed", ctypes.c_int64),
        ("frames_dropped", ctypes.c_int64),
        ("updates", ctypes.c_int64),
        ("faults", ctypes.c_uint32),
    ]


def load(path):
    lib = ctypes.CDLL(path)
    handle = ctypes.c_void_p
    lib.vantage_runtime_version.restype = ctypes.c_char_p
    lib.vantage_last_error.restype = ctypes.c_char_p
    lib.vantage_runtime_open.argtypes = [ctypes.c_char_p, ctypes.POINTER(handle)]
    lib.vantage_runtime_frame_size.argtypes = [handle, ctypes.POINTER(ctypes.c_int32),
                                               ctypes.POINTER(ctypes.c_int32)]
    lib.vantage_runtime_add_sensor_sample.argtypes = [handle, ctypes.c_int64] + [ctypes.c_double] * 4
    lib.vantage_runtime_add_frame.argtypes = [handle, ctypes.c_char_p, ctypes.c_int32,
                                              ctypes.c_int32, ctypes.c_int32, ctypes.c_int64]
    lib.vantage_runtime_orientation.argtypes = [handle, ctypes.c_int64, ctypes.c_double * 4]
    lib.vantage_runtime_status.argtypes = [handle, ctypes.c_int64, ctypes.POINTER(Status)]
    lib.vantage_runtime_flush.argtypes = [handle]
    lib.vantage_runtime_close.argtypes = [handle]
    lib.vantage_runtime_close.restype = None
    return lib


def check(lib, code, what):
    if code != 0:
        sys.exit("%s: error %d: %s" % (what, code, lib.vantage_last_error().decode()))


def read_grey_png(path):
    """(width, height, pixels) of an 8-bit grey, non-interlaced PNG."""
    data = open(path, "rb").read()
    pos, idat, header = 8, [], None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        pos += 12 + n
    width, height, depth, colour, _, _, interlace = header
    if depth != 8 or colour != 0 or interlace != 0:
        sys.exit("%s: not an 8-bit grey PNG" % path)
    raw = zlib.decompress(b"".join(idat))
    out, previous = bytearray(), bytes(width)
    for y in range(height):
        kind = raw[y * (width + 1)]
        row = raw[y * (width + 1) + 1:(y + 1) * (width + 1)]
        if kind == 0:
            line = bytes(row)
        elif kind == 1:  # Sub: what OpenCV writes, fast with a running sum
            line = bytes(v & 255 for v in itertools.accumulate(row))
        elif kind == 2:
            line = bytes((a + b) & 255 for a, b in zip(row, previous))
        else:  # Average and Paeth: byte by byte
            line = bytearray(width)
            for x in range(width):
                left = line[x - 1] if x else 0
                up, corner = previous[x], (previous[x - 1] if x else 0)
                if kind == 3:
                    pred = (left + up) // 2
                else:
                    p = left + up - corner
                    pa, pb, pc = abs(p - left), abs(p - up), abs(p - corner)
                    pred = left if pa <= pb and pa <= pc else (up if pb <= pc else corner)
                line[x] = (row[x] + pred) & 255
            line = bytes(line)
        out += line
        previous = line
    return width, height, bytes(out)


def azimuth_pitch_roll(q):
    """Euler angles of R_VW (docs/conventions.md: R = Rz(roll) Rx(pitch) Ry(azimuth))."""
    w, x, y, z = q
    r01, r11 = 2 * (x * y - w * z), 1 - 2 * (x * x + z * z)
    r20, r21, r22 = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)
    deg = math.degrees
    return deg(math.atan2(r20, r22)), deg(math.asin(max(-1.0, min(1.0, -r21)))), deg(math.atan2(r01, r11))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("site")
    parser.add_argument("recording")
    parser.add_argument("--lib", default=os.environ.get("VANTAGE_RUNTIME_LIB")
                        or ctypes.util.find_library("vantage_runtime"),
                        help="libvantage_runtime.so (default: $VANTAGE_RUNTIME_LIB, else the system's)")
    parser.add_argument("--write-gray", help="also write the frames as raw grey bytes here")
    args = parser.parse_args()
    if not args.lib:
        sys.exit("libvantage_runtime not found: give --lib PATH")
    lib = load(args.lib)
    meta = json.load(open(os.path.join(args.recording, "meta.json")))
    if meta["frames"]["storage"] != "png":
        sys.exit("%s: the frames must be PNG (vantage-sim --frames png)" % args.recording)

    rt = ctypes.c_void_p()
    check(lib, lib.vantage_runtime_open(args.site.encode(), ctypes.byref(rt)), "vantage_runtime_open")
    print("vantage runtime %s" % lib.vantage_runtime_version().decode())
    w, h = ctypes.c_int32(), ctypes.c_int32()
    check(lib, lib.vantage_runtime_frame_size(rt, ctypes.byref(w), ctypes.byref(h)), "frame_size")

    with open(os.path.join(args.recording, "sensor.csv")) as f:
        samples = [(int(r["t_ns"]), float(r["qw"]), float(r["qx"]), float(r["qy"]), float(r["qz"]))
                   for r in csv.DictReader(f)]
    with open(os.path.join(args.recording, "frames.csv")) as f:
        frames = [(int(r["index"]), int(r["t_ns"])) for r in csv.DictReader(f)]
    gray = open(args.write_gray, "wb") if args.write_gray else None

    next_sample, next_print, q = 0, frames[0][1], (ctypes.c_double * 4)()
    for index, t in frames:
        while next_sample < len(samples) and samples[next_sample][0] <= t:
            check(lib, lib.vantage_runtime_add_sensor_sample(rt, *samples[next_sample]), "add_sensor_sample")
            next_sample += 1
        lib.vantage_runtime_flush(rt)  # offline: every frame matched
        width, height, pixels = read_grey_png(os.path.join(args.recording, "frames", "%06d.png" % index))
        if (width, height) != (w.value, h.value):
            sys.exit("frame %d is %dx%d, the site's camera %dx%d" % (index, width, height, w.value, h.value))
        if gray:
            gray.write(pixels)
        check(lib, lib.vantage_runtime_add_frame(rt, pixels, width, height, width, t), "add_frame")
        lib.vantage_runtime_flush(rt)
        if t >= next_print and lib.vantage_runtime_orientation(rt, t, q) == 0:
            next_print += 500_000_000
            az, pitch, roll = azimuth_pitch_roll(list(q))
            print("t %6.3f s  R_VW q_wxyz %.6f %.6f %.6f %.6f  azimuth %8.3f pitch %7.3f roll %7.3f deg"
                  % ((t - frames[0][1]) * 1e-9, q[0], q[1], q[2], q[3], az, pitch, roll))
    status = Status()
    check(lib, lib.vantage_runtime_status(rt, frames[-1][1], ctypes.byref(status)), "status")
    print("%d frames: %d matched, %d updates; landmarks used %d of %d; correction %.3f deg; faults 0x%x"
          % (status.frames, status.frames_processed, status.updates, status.landmarks_used,
             status.landmarks_enabled, status.correction_deg, status.faults))
    lib.vantage_runtime_close(rt)
    return 0 if status.updates > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
