#!/usr/bin/python3
"""Runs every run-time-against-error study, one after the other.

    run_all.py BUILD_BIN_DIR OUT_DIR [--only schaefer_turek,settling_disc,borehole,borehole_window,skipping] [--keep-runs]

Each study is its own script (STUDY.py BUILD_BIN_DIR OUT_DIR) and writes OUT_DIR/STUDY.{csv,png,md}.
They run one at a time, never side by side, so that their wall times do not disturb each other.
A failed study does not stop the others; the exit code is 1 if any failed, naming them.
"""
import argparse
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
STUDIES = ["schaefer_turek", "settling_disc", "borehole", "borehole_window", "skipping"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bin", help="build/bin directory")
    ap.add_argument("out", help="output directory")
    ap.add_argument("--only", default=",".join(STUDIES), help="comma-separated studies to run")
    ap.add_argument("--keep-runs", action="store_true", help="keep the run folders under OUT/runs/")
    args = ap.parse_args()
    chosen = args.only.split(",")
    unknown = [s for s in chosen if s not in STUDIES]
    if unknown:
        ap.error("unknown studies %s (known: %s)" % (", ".join(unknown), ", ".join(STUDIES)))
    failed = []
    for study in chosen:
        cmd = [sys.executable, str(HERE / (study + ".py")), args.bin, args.out]
        if args.keep_runs:
            cmd.append("--keep-runs")
        print("=== %s" % study, flush=True)
        t0 = time.perf_counter()
        rc = subprocess.run(cmd).returncode
        print("=== %s: %s in %.0f s" % (study, "done" if rc == 0 else "FAILED (exit %d)" % rc,
                                       time.perf_counter() - t0), flush=True)
        if rc != 0:
            failed.append(study)
    if failed:
        print("run_all.py: failed studies: %s" % ", ".join(failed), file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
