#!/usr/bin/env python3
"""Convert a job's snapshots.h5 into a HOOMD-blue GSD trajectory (OVITO and HOOMD open it).

    to_gsd.py JOB_DIR/snapshots.h5 -o trajectory.gsd [--frames FIRST:LAST]

Needs Debian's python3-h5py and python3-gsd. Each frame of snapshots.h5 becomes one GSD
frame: the box with the Lees-Edwards shift as its xz tilt factor (shift / Lz), the particles
with type "small" or "large", diameter 2a, velocity, and positions translated by half the box into HOOMD's
origin-centred cell. Lengths stay in units of the small radius a_s; velocities in a_s/t0.
FIRST:LAST selects frames as a Python slice (":" all, "3:" from the fourth on, "5" only frame 5).
"""
import argparse
import sys

import h5py
import numpy as np
import gsd.hoomd


def frame_slice(text, count):
    if ":" not in text:
        k = int(text)
        return range(k, k + 1) if 0 <= k < count else range(0)
    first, last = text.split(":", 1)
    return range(count)[slice(int(first) if first else None, int(last) if last else None)]


def centred(position, lx, ly, lz, tilt):
    """Positions in [0, L) of the sheared box -> the same points' images in HOOMD's cell."""
    p = np.array(position, dtype=float)
    s3 = p[:, 2] / lz - 0.5
    s3 -= np.floor(s3 + 0.5)
    z = s3 * lz
    y = p[:, 1] - ly / 2
    y -= ly * np.floor(y / ly + 0.5)
    # The gradient layer at fractional height s3 starts tilt * s3 along x.
    x = p[:, 0] - lx / 2 - tilt * s3
    x -= lx * np.floor(x / lx + 0.5)
    return np.stack([x + tilt * s3, y, z], axis=1)


def convert(h5_path, out_path, frames_text=":"):
    with h5py.File(h5_path, "r") as f:
        group = f["frames"]
        count = int(group.attrs["count"])
        written = 0
        with gsd.hoomd.open(out_path, mode="wb") as traj:
            for k in frame_slice(frames_text, count):
                fr = group["%06d" % k]
                lx, ly, lz = (float(fr.attrs[n]) for n in ("Lx", "Ly", "Lz"))
                shift = float(fr.attrs["shift"])
                tilt = shift - lx if shift > lx / 2 else shift
                snap = gsd.hoomd.Snapshot()
                snap.configuration.step = k
                snap.configuration.box = [lx, ly, lz, 0.0, tilt / lz, 0.0]
                species = np.asarray(fr["species"][:], dtype=np.uint32)
                snap.particles.N = len(species)
                snap.particles.types = ["small", "large"]
                snap.particles.typeid = species
                snap.particles.diameter = 2 * np.asarray(fr["radius"][:], dtype=np.float32)
                snap.particles.position = centred(fr["position"][:], lx, ly, lz, tilt).astype(np.float32)
                snap.particles.velocity = np.asarray(fr["velocity"][:], dtype=np.float32)
                traj.append(snap)
                written += 1
    return written


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("snapshots", help="a job's snapshots.h5")
    ap.add_argument("-o", "--out", required=True, help="the GSD file to write")
    ap.add_argument("--frames", default=":", help="FIRST:LAST, a Python slice of frame indices")
    args = ap.parse_args(argv)
    try:
        n = convert(args.snapshots, args.out, args.frames)
    except (OSError, KeyError, ValueError) as e:
        print("to_gsd: %s: %s" % (args.snapshots, e), file=sys.stderr)
        return 2
    print("wrote %d frames to %s" % (n, args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
