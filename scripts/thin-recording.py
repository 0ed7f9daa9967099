#!/usr/bin/env python3
"""Thins a run's recording at random and evaluates it again: docs/reliability.md, "Where the change
under loss comes from" (the thinning table).

    scripts/thin-recording.py RUN_DIR OUT_DIR SEED LOSS DROP

RUN_DIR is the --out folder of `navcal run` (its recording/ and calib.yaml). Each telemetry line is
dropped with probability LOSS, each frame but the first with probability DROP (its detections and
truth rows with it), drawn from SEED; then `navcal evaluate --recording` writes OUT_DIR. Prints one
line: drift rate, its 95 % interval (two numbers) and the time offset, or FAIL and the reason.
The navcal binary is $NAVCAL (default build/tools/navcal).

The table's draws, seeds 1-5, 20 each (RUN_DIR/bN from `navcal run scenarios/quick.yaml --seed N
--no-keep-video --out RUN_DIR/bN`):
    for s in 1 2 3 4 5; do for r in $(seq 20); do
      echo "$s $r $(scripts/thin-recording.py runs/b$s /tmp/thin $((s*1000+r)) 0.3 0.1)"; done; done
"""
import json
import os
import random
import shutil
import subprocess
import sys


def main():
    src, out, seed, loss, drop = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
    navcal = os.environ.get("NAVCAL", "build/tools/navcal")
    rng = random.Random(seed)
    rec = os.path.join(out, "recording")
    if os.path.exists(out):
        shutil.rmtree(out)
    shutil.copytree(os.path.join(src, "recording"), rec)
    with open(os.path.join(src, "recording", "telemetry.log")) as f:
        lines = f.readlines()
    with open(os.path.join(rec, "telemetry.log"), "w") as f:
        f.writelines(line for line in lines if rng.random() >= loss)
    with open(os.path.join(src, "recording", "frames.csv")) as f:
        frames = f.readlines()
    kept_frames = [frames[0]] + [row for row in frames[1:] if rng.random() >= drop or row.split(",")[0] == "0"]
    kept = {row.split(",")[0] for row in kept_frames[1:]}
    with open(os.path.join(rec, "frames.csv"), "w") as f:
        f.writelines(kept_frames)
    for name in ("detections.csv", "truth.csv"):
        with open(os.path.join(src, "recording", name)) as f:
            rows = f.readlines()
        with open(os.path.join(rec, name), "w") as f:
            f.writelines([rows[0]] + [row for row in rows[1:] if row.split(",")[0] in kept])
    r = subprocess.run([navcal, "evaluate", "--recording", rec, "--calib", os.path.join(src, "calib.yaml"), "--out", out],
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    if r.returncode:
        print("FAIL", r.stderr.decode().strip()[:300])
        return
    with open(os.path.join(out, "report.json")) as f:
        drift = json.load(f)
    print(drift["drift"]["rate_mm_per_m"], *drift["drift"]["rate_ci95_mm_per_m"], drift["sync"]["time_offset_s"])


if __name__ == "__main__":
    main()
