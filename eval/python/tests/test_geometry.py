"""DCRE of one pose pair, depth maps and renders from Python equal the CLI's numbers."""
import numpy as np
import pytest

import rio10
from conftest import run_cli


def frame_path(world, frame, suffix):
    sequence, stem = frame.split("/")
    return world / sequence[:5] / sequence / f"{stem}.{suffix}"


def test_dcre_of_one_pair_equals_errors_txt(world, ground_truth, predicted, cli_eval):
    frames, _, rows = predicted[:3]
    errors = rio10.read_errors(cli_eval / "errors.txt")
    truth = ground_truth.as_dict()
    for k in (0, 3):
        frame = errors["frames"][k]
        depth = rio10.read_depth(frame_path(world, frame, "rendered.depth.png"))
        # `rio10 eval` takes val ground truth from the frame's pose.txt.
        true_pose = np.loadtxt(frame_path(world, frame, "pose.txt"))
        value = rio10.dcre(depth, intrinsics=rio10.intrinsics(frame.split("/")[0], data=world),
                           truth=true_pose, estimate=rows[frames.index(frame)])
        assert value == pytest.approx(errors["dcre"][k], rel=1e-12, abs=1e-15)
    depth = rio10.read_depth(frame_path(world, frames[0], "rendered.depth.png"))
    assert rio10.dcre(depth, intrinsics=rio10.intrinsics(frames[0].split("/")[0], data=world),
                      truth=truth[frames[0]], estimate=truth[frames[0]]) == 0


def test_dcre_of_an_empty_depth_map_raises():
    with pytest.raises(rio10.Rio10Error, match="valid pixel"):
        rio10.dcre(np.zeros((96, 54), np.uint16), intrinsics=(500, 500, 270, 480),
                   truth=np.eye(4), estimate=np.eye(4))


def test_render_equals_rio10_render(world, ground_truth, work):
    frames = ground_truth.frames[:3]
    sequence = frames[0].split("/")[0]
    mesh = world / "models" / sequence / "mesh.obj"
    labels = world / "models" / sequence / "labels.ply"
    poses = rio10.read_poses({f: m for f, m in ground_truth.as_dict().items() if f in frames},
                             convention="camera-to-world")
    camera = rio10.intrinsics(sequence, data=world)
    fx_fy_cx_cy = [camera[k] * 108 / 540 for k in ("fx", "fy", "cx", "cy")]
    views = rio10.render(mesh, poses, intrinsics=fx_fy_cx_cy, image_size=(108, 192),
                         labels=labels, outputs=("depth", "instances", "color"))
    assert views["depth_mm"].shape == (3, 192, 108) and views["depth_mm"].dtype == np.uint16
    assert views["color"].shape == (3, 192, 108, 3)
    assert (views["depth_mm"] > 0).mean() > 0.5
    assert len(np.unique(views["instances"])) > 1
    pose_file = work / "render_poses.txt"
    pose_file.write_text("".join(f"{f} {' '.join(repr(float(v)) for v in row)}\n"
                                 for f, row in zip(poses.frames, poses.rows())))
    out = work / "cli_render"
    run_cli("render", "--mesh", mesh, "--labels", labels, "--poses", pose_file,
            "--intrinsics", ",".join(repr(v) for v in fx_fy_cx_cy), "--width", 108, "--height",
            192, "--what", "depth", "--out", out, "--quiet")
    rendered = sorted(out.rglob("*depth*.png"))
    assert len(rendered) == 3
    for k, frame in enumerate(poses.frames):
        path = next(p for p in rendered if frame.split("/")[1] in p.name)
        np.testing.assert_array_equal(rio10.read_depth(path), views["depth_mm"][k])
