"""Shared inputs of the rio10 Python tests: a small synthetic RIO10 world written by
`rio10 synth`, its val stats.txt from `rio10 stats`, and predictions perturbed from the val
ground truth, scored by both the CLI (the executable in RIO10_EXE) and the module."""
import collections
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import rio10


def run_cli(*args, check=True):
    """Runs `rio10 ARGS...`; returns the CompletedProcess (text)."""
    exe = os.environ.get("RIO10_EXE")
    if not exe:
        pytest.fail("RIO10_EXE is not set (run the tests through ctest)")
    result = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
    if check and result.returncode != 0:
        pytest.fail(f"rio10 {' '.join(map(str, args))} failed ({result.returncode}):\n"
                    f"{result.stderr}")
    return result


@pytest.fixture(scope="session")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("rio10_python")


@pytest.fixture(scope="session")
def world(work):
    root = work / "world"
    run_cli("synth", "--out", root, "--hidden-gt", work / "world.hidden", "--scenes", 1,
            "--rescans", 2, "--frames", 12, "--width", 108, "--quiet")
    return root


@pytest.fixture(scope="session")
def stats(world, work):
    path = work / "stats.txt"
    run_cli("stats", "--data", world, "--split", "val", "--out", path, "--jobs", 2, "--quiet")
    return path


@pytest.fixture(scope="session")
def ground_truth(world, work):
    """The val ground truth (the hidden folder's val_gt.txt) as read by the module."""
    return rio10.read_poses(work / "world.hidden" / "val_gt.txt")


def _random_rotations(rng, n, max_deg):
    axes = rng.normal(size=(n, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.radians(rng.uniform(0, max_deg, size=n))
    k = np.zeros((n, 3, 3))
    k[:, 0, 1], k[:, 0, 2], k[:, 1, 2] = -axes[:, 2], axes[:, 1], -axes[:, 0]
    k[:, 1, 0], k[:, 2, 0], k[:, 2, 1] = axes[:, 2], -axes[:, 1], axes[:, 0]
    s, c = np.sin(angles)[:, None, None], np.cos(angles)[:, None, None]
    return np.eye(3) + s * k + (1 - c) * (k @ k)


def _quaternions(rotations):
    """(N, 3, 3) rotations -> (N, 4) unit quaternions qw qx qy qz, w >= 0 (numpy only)."""
    out = np.empty((len(rotations), 4))
    for k, r in enumerate(rotations):
        w = np.sqrt(max(0.0, 1 + r[0, 0] + r[1, 1] + r[2, 2])) / 2
        x = np.copysign(np.sqrt(max(0.0, 1 + r[0, 0] - r[1, 1] - r[2, 2])) / 2, r[2, 1] - r[1, 2])
        y = np.copysign(np.sqrt(max(0.0, 1 - r[0, 0] + r[1, 1] - r[2, 2])) / 2, r[0, 2] - r[2, 0])
        z = np.copysign(np.sqrt(max(0.0, 1 - r[0, 0] - r[1, 1] + r[2, 2])) / 2, r[1, 0] - r[0, 1])
        out[k] = np.array([w, x, y, z]) / np.linalg.norm([w, x, y, z])
    return out


Predicted = collections.namedtuple("Predicted", "frames matrices rows confidence path")


@pytest.fixture(scope="session")
def predicted(ground_truth, work):
    """Perturbed ground truth, the last frame left out (a missing prediction): frames,
    (N, 4, 4) camera-to-world matrices, their (N, 7) rows computed here in numpy, confidences,
    and the pose file of those rows on disk (shortest round-trip numbers, as Python prints)."""
    rng = np.random.default_rng(7)
    truth = ground_truth.matrices()[:-1]
    frames = ground_truth.frames[:-1]
    n = len(frames)
    matrices = truth.copy()
    matrices[:, :3, :3] = truth[:, :3, :3] @ _random_rotations(rng, n, 12.0)
    matrices[:, :3, 3] += rng.normal(scale=0.15, size=(n, 3))
    confidence = rng.uniform(0, 1, size=n)
    rows = np.hstack([_quaternions(matrices[:, :3, :3]), matrices[:, :3, 3]])
    path = work / "pred.txt"
    path.write_text("".join(
        f"{f} {' '.join(repr(float(v)) for v in row)} {float(c)!r}\n"
        for f, row, c in zip(frames, rows, confidence)))
    return Predicted(frames, matrices, rows, confidence, path)


@pytest.fixture(scope="session")
def cli_eval(world, stats, predicted, work):
    """`rio10 eval --stats` of the prediction file: its output folder."""
    out = work / "cli_eval"
    run_cli("eval", "--data", world, "--split", "val", "--stats", stats, "--quiet", "--out", out,
            predicted.path)
    return out


def read_json(path):
    return json.loads(pathlib.Path(path).read_text())
