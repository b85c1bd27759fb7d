#!/usr/bin/env python3
"""lfdem's snapshot files read by readers nobody here wrote (Debian's python3-ase, python3-gsd,
python3-h5py), against what h5py reads from snapshots.h5.

    readers_test.py LFDEM_BINARY TO_GSD_PY WORK_DIR

1. h5py opens snapshots.h5 while `lfdem run` is still writing it (no file lock, no SWMR), and
   the frame it reads then is the frame the finished file holds.
2. `lfdem export --format extxyz` read by ase.io.read(..., index=":"): the same positions,
   cell (Lattice with the Lees-Edwards tilt) and radii, bit for bit (the writer prints %.17g,
   which reads back to the same double).
3. `lfdem export --format lammps-dump` read by ase.io.read(..., format="lammps-dump-text"):
   the same positions bit for bit, the cell to 1e-12 L (ASE rebuilds it from the bounding box
   and tilt), species as the types. ASE's dump reader drops a `radius` column (it keeps only
   x/v/f/q and c_/f_/v_ columns), so the radii are checked from the column numpy reads.
4. examples/to_gsd.py's GSD read by gsd.hoomd: the box (xz = tilt/Lz), typeid = species,
   diameter = 2 radius, and each position an image of the frame's under the sheared box's
   periodicity, inside HOOMD's origin-centred cell (float32: 1e-5 L).
Exits non-zero with a message on the first failure.
"""
import os
import shutil
import subprocess
import sys
import time

import ase.io
import gsd.hoomd
import h5py
import numpy as np

LFDEM, TO_GSD, WORK = sys.argv[1], sys.argv[2], sys.argv[3]


def run(*args, **kw):
    r = subprocess.run([str(a) for a in args], cwd=WORK, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit("failed (%d): %s\n%s%s" % (r.returncode, " ".join(map(str, args)), r.stdout, r.stderr))
    return r


def check(cond, what):
    if not cond:
        sys.exit("FAIL: " + what)
    print("ok:", what)


def h5_frames(path):
    with h5py.File(path, "r") as f:
        g = f["frames"]
        out = []
        for k in range(int(g.attrs["count"])):
            fr = g["%06d" % k]
            out.append({
                "position": fr["position"][:], "radius": fr["radius"][:], "species": fr["species"][:],
                **{n: float(fr.attrs[n]) for n in ("Lx", "Ly", "Lz", "shift", "strain")}})
        return out


def tilt(fr):
    return fr["shift"] - fr["Lx"] if fr["shift"] > fr["Lx"] / 2 else fr["shift"]


def cell(fr):
    return np.array([[fr["Lx"], 0, 0], [0, fr["Ly"], 0], [tilt(fr), 0, fr["Lz"]]])


shutil.rmtree(WORK, ignore_errors=True)  # a fresh job directory each time
os.makedirs(WORK)
run(LFDEM, "generate", "--particles", 80, "--phi", 0.5, "--size-ratio", 1.4, "--large-fraction", 0.5,
    "--seed", 3, "-o", "conf.dat")

# 1. Mid-run: a run long enough that it is still going when its second frame is on disk.
with open(os.path.join(WORK, "long.json"), "w") as f:
    f.write('{"configuration": {"file": "conf.dat"}, "control": {"stress": 5}, "strain": 3,'
            ' "output": {"every_strain": 0.01, "snapshot_every_strain": 0.02}}')
job = subprocess.Popen([LFDEM, "run", "long.json", "--out", "long"], cwd=WORK,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
h5 = os.path.join(WORK, "long", "snapshots.h5")
mid = None
deadline = time.time() + 120
while time.time() < deadline and job.poll() is None and mid is None:
    time.sleep(0.05)
    try:
        with h5py.File(h5, "r") as f:
            if int(f["frames"].attrs["count"]) >= 2:
                mid = f["frames/000001/position"][:]
                still_running = job.poll() is None
    except (OSError, KeyError, RuntimeError, ValueError):
        pass  # not created yet, or caught between two writes (no SWMR): try again
if mid is None:
    job.kill()
    sys.exit("FAIL: h5py never read frame 1 of %s while the run went on (exit %s)" % (h5, job.poll()))
check(still_running, "h5py read frame 1 of snapshots.h5 while lfdem run was still writing it")
job.terminate()  # the rest of the run is not needed; a signal leaves the frames it wrote
job.wait(timeout=60)
after = h5py.File(os.path.join(WORK, "long", "snapshots.h5"), "r")
after_pos = after["frames/000001/position"][:] if int(after["frames"].attrs["count"]) >= 2 else None
after.close()
if after_pos is None:
    # The run was stopped between the marker and a clean close: the log is authoritative and
    # export reads it.
    run(LFDEM, "export", "long/snapshots.h5", "--format", "extxyz", "--frames", "1", "-o", "mid.xyz")
    after_pos = ase.io.read(os.path.join(WORK, "mid.xyz"), index=0, format="extxyz").positions
check(np.array_equal(mid, after_pos), "the frame read mid-run is the frame the file keeps")

# 2-4. A short complete run with contacts and a Lees-Edwards shift that wraps.
with open(os.path.join(WORK, "short.json"), "w") as f:
    f.write('{"configuration": {"file": "conf.dat"}, "control": {"stress": 5}, "strain": 0.8,'
            ' "output": {"every_strain": 0.02, "snapshot_every_strain": 0.1}}')
run(LFDEM, "run", "short.json", "--out", "out")
frames = h5_frames(os.path.join(WORK, "out", "snapshots.h5"))
check(len(frames) == 9, "9 frames at strain 0, 0.1, ..., 0.8 (got %d)" % len(frames))
check(any(abs(tilt(fr)) > 0.1 for fr in frames), "some frame has a tilted cell")

run(LFDEM, "export", "out/snapshots.h5", "--format", "extxyz", "-o", "all.xyz")
images = ase.io.read(os.path.join(WORK, "all.xyz"), index=":", format="extxyz")
check(len(images) == len(frames), "ASE reads every extxyz frame")
for k, (a, fr) in enumerate(zip(images, frames)):
    if not (np.array_equal(a.positions, fr["position"]) and np.array_equal(a.cell.array, cell(fr))
            and np.array_equal(a.arrays["radius"], fr["radius"])
            and np.array_equal(a.numbers, fr["species"] + 1) and all(a.pbc)):
        sys.exit("FAIL: extxyz frame %d differs from snapshots.h5" % k)
    if abs(a.info["strain"] - fr["strain"]) != 0:
        sys.exit("FAIL: extxyz frame %d strain %r, h5 %r" % (k, a.info["strain"], fr["strain"]))
check(True, "extxyz: positions, cell, radii, species, strain bit-equal to h5py's")

run(LFDEM, "export", "out/snapshots.h5", "--format", "lammps-dump", "--frames", "2:", "-o", "all.dump")
dumps = ase.io.read(os.path.join(WORK, "all.dump"), index=":", format="lammps-dump-text")
check(len(dumps) == len(frames) - 2, "ASE reads the dump's frames 2.. (--frames 2:)")
# The radius column, which ASE does not keep: numpy over the ATOMS blocks.
with open(os.path.join(WORK, "all.dump")) as f:
    text = f.read().split("ITEM: TIMESTEP\n")[1:]
radii = []
for block in text:
    lines = block.split("\n")
    header = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    names = lines[header].split()[2:]
    rows = np.loadtxt(lines[header + 1:header + 1 + int(lines[2])])
    radii.append(rows[np.argsort(rows[:, 0]), names.index("radius")])
for k, (a, fr, r) in enumerate(zip(dumps, frames[2:], radii)):
    L = max(fr["Lx"], fr["Lz"])
    if not (np.array_equal(a.positions, fr["position"])
            and np.allclose(a.cell.array, cell(fr), rtol=0, atol=1e-12 * L)
            and np.array_equal(a.numbers, fr["species"] + 1) and np.array_equal(r, fr["radius"])):
        sys.exit("FAIL: lammps-dump frame %d differs from snapshots.h5:\n%s\n%s" % (k + 2, a.cell.array, cell(fr)))
check(True, "lammps-dump: positions bit-equal, triclinic cell to 1e-12 L, types and radii as in h5")

run(sys.executable, TO_GSD, "out/snapshots.h5", "-o", "traj.gsd")
with gsd.hoomd.open(os.path.join(WORK, "traj.gsd"), "rb") as traj:
    check(len(traj) == len(frames), "gsd.hoomd reads every frame")
    for k, (s, fr) in enumerate(zip(traj, frames)):
        Lx, Ly, Lz, t = fr["Lx"], fr["Ly"], fr["Lz"], tilt(fr)
        tol = 1e-5 * max(Lx, Lz)
        box_ok = np.allclose(s.configuration.box, [Lx, Ly, Lz, 0, t / Lz, 0], rtol=1e-6, atol=1e-6)
        p = s.particles.position.astype(float)
        # An image of the frame's point under the sheared box's periodicity (a1 = Lx e_x,
        # a2 = Ly e_y, a3 = t e_x + Lz e_z), after the translation by half the box.
        d = p - (fr["position"] - [Lx / 2, Ly / 2, Lz / 2])
        n3 = np.round(d[:, 2] / Lz)
        d -= np.outer(n3, [t, 0, Lz])
        d[:, 1] -= Ly * np.round(d[:, 1] / Ly)
        d[:, 0] -= Lx * np.round(d[:, 0] / Lx)
        s3 = p[:, 2] / Lz
        s1 = (p[:, 0] - t * s3) / Lx
        inside = np.all(np.abs(np.stack([s1, p[:, 1] / Ly, s3])) <= 0.5 + 1e-6)
        if not (box_ok and np.abs(d).max() < tol and inside
                and np.array_equal(s.particles.typeid, fr["species"])
                and np.allclose(s.particles.diameter, 2 * fr["radius"], rtol=1e-7)):
            sys.exit("FAIL: gsd frame %d: box %s, image error %g, inside %s" % (k, box_ok, np.abs(d).max(), inside))
check(True, "gsd: box with xz = tilt/Lz, positions images of h5py's (1e-5 L), typeid, diameter")
print("all reader checks passed")
