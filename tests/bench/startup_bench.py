#!/usr/bin/env python3
"""Start-up of `rio10` verbs against `python3 -c pass`, side by side in one run.

    tests/bench/startup_bench.py [--rio10 LABEL=PATH ...] [--rounds N] [--work DIR]

Each round runs every command once, in turn, so every command sees the same machine load:
`python3 -c pass` (the reference process), `rio10 version`, `rio10 validate` of a 10-line pose
file and a one-frame `rio10 eval` on a synthetic world (made once with `rio10 synth` in
--work). Several --rio10 executables (e.g. before=/old/build/rio10 after=build/rio10) are
measured in the same rounds. Prints a Markdown table: median and best wall time, the ratio of
the medians to the reference, median peak resident memory (getrusage of the child) and the
shared libraries the process loaded (LD_DEBUG=files, one extra run). Every command runs
under GNU time (/usr/bin/time), which reports the peak memory. Figures go to
docs/PERFORMANCE.md ("Start-up").
"""

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def run_once(argv, cwd):
    """Wall seconds and peak RSS (KiB) of one run; fails loudly on a non-zero exit.

    The peak comes from GNU time, not from this process's wait4: a child forked from Python
    keeps the interpreter's ~15 MiB high-water mark across exec, GNU time's is ~2 MiB."""
    peak_file = Path(cwd) / "peak_rss.txt"
    start = time.perf_counter()
    child = subprocess.run(["/usr/bin/time", "-f", "%M", "-o", str(peak_file)] + argv, cwd=cwd,
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    wall = time.perf_counter() - start
    if child.returncode != 0:
        sys.exit(f"{' '.join(argv)}: exit code {child.returncode}\n"
                 f"{child.stderr.decode(errors='replace')}")
    return wall, int(peak_file.read_text().split()[-1])


def loaded_libraries(argv, cwd):
    """The shared objects the dynamic loader opened for one run (dlopen included)."""
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, LD_DEBUG="files", LD_DEBUG_OUTPUT=str(Path(tmp) / "ld"))
        subprocess.run(argv, cwd=cwd, env=env, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, check=True)
        names = set()
        for log in Path(tmp).iterdir():
            for line in log.read_text(errors="replace").splitlines():
                # "     123:\tfile=libfoo.so.1 [0];  needed by ..." / "... dynamically loaded by"
                if "file=" in line and ("needed by" in line or "dynamically loaded by" in line):
                    names.add(Path(line.split("file=", 1)[1].split()[0]).name)
        return len(names)


def make_worlds(rio10, work):
    """A 10-frame and a 1-frame synthetic world with their prediction files (val split)."""
    inputs = {}
    for name, frames in (("world10", 10), ("world1", 1)):
        root = work / name
        if not (root / "synth.json").exists():
            subprocess.run([rio10, "synth", "--out", str(root), "--scenes", "1", "--rescans", "2",
                            "--frames", str(frames), "--quiet", "--force"], check=True)
        gt = (work / f"{name}.hidden" / "val_gt.txt").read_text().splitlines()
        pred = work / f"{name}_pred.txt"
        pred.write_text("".join(line + "\n" for line in gt if not line.startswith("#")))
        inputs[name] = (root, pred)
    return inputs


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rio10", action="append", default=[],
                        help="LABEL=PATH of a rio10 executable (default: here=build/rio10)")
    parser.add_argument("--rounds", type=int, default=30)
    parser.add_argument("--work", type=Path, default=Path("/tmp/rio10_startup_bench"))
    args = parser.parse_args()
    executables = [spec.split("=", 1) for spec in args.rio10] or [["here", "build/rio10"]]
    executables = [(label, str(Path(path).resolve())) for label, path in executables]
    args.work.mkdir(parents=True, exist_ok=True)
    inputs = make_worlds(executables[0][1], args.work)
    world10, pred10 = inputs["world10"]
    world1, pred1 = inputs["world1"]

    commands = [("reference", "`python3 -c pass`", [sys.executable, "-c", "pass"])]
    for label, rio10 in executables:
        eval_out = args.work / f"eval_{label}"
        commands += [
            (label, "`rio10 version`", [rio10, "version"]),
            (label, "`rio10 validate` (10 lines)",
             [rio10, "validate", "--data", str(world10), "--quiet", str(pred10)]),
            (label, "`rio10 eval` (1 frame)",
             [rio10, "eval", "--data", str(world1), "--out", str(eval_out), "--quiet", str(pred1)]),
        ]
    walls = {index: [] for index in range(len(commands))}
    rss = {index: [] for index in range(len(commands))}
    for index, (_, _, argv) in enumerate(commands):  # warm the page cache once
        run_once(argv, args.work)
    for _ in range(args.rounds):
        for index, (_, _, argv) in enumerate(commands):
            wall, peak = run_once(argv, args.work)
            walls[index].append(wall)
            rss[index].append(peak)

    reference = statistics.median(walls[0])
    load = os.getloadavg()
    print(f"{args.rounds} rounds, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}, "
          f"{os.cpu_count()} cores\n")
    print("| build | command | median wall | best wall | vs. reference | peak RSS | libraries |")
    print("|---|---|---|---|---|---|---|")
    for index, (label, name, argv) in enumerate(commands):
        median = statistics.median(walls[index])
        print(f"| {label} | {name} | {median * 1e3:.1f} ms | {min(walls[index]) * 1e3:.1f} ms | "
              f"{median / reference:.2f}x | {statistics.median(rss[index]) / 1024:.1f} MiB | "
              f"{loaded_libraries(argv, args.work)} |")
    shutil.rmtree(args.work / "ld", ignore_errors=True)


if __name__ == "__main__":
    main()
