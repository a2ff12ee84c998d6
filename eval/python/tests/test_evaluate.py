"""rio10.evaluate, validate, filters and read_stats give what the CLI gives on the same inputs."""
import json
import pathlib
import warnings

import numpy as np
import pytest

import rio10
from conftest import read_json, run_cli


def test_evaluate_file_equals_cli_outputs(world, stats, predicted, cli_eval, work):
    out = work / "py_eval_file"
    result = rio10.evaluate(predicted.path, data=world, split="val", stats=stats, out=out)
    assert result.summary == read_json(cli_eval / "summary.json")
    assert result.errors_text == (cli_eval / "errors.txt").read_text()
    assert result.summary_text == (cli_eval / "summary.txt").read_text()
    for name in ("errors.txt", "summary.json", "summary.txt"):
        assert (out / name).read_bytes() == (cli_eval / name).read_bytes(), name


def test_evaluate_numpy_array_equals_cli(world, stats, predicted, cli_eval):
    frames, _, rows, confidence = predicted[:4]
    array = np.hstack([rows, confidence[:, None]])
    result = rio10.evaluate(array, frames=frames, data=pathlib.Path(world), split="val",
                            stats=pathlib.Path(stats), convention="camera-to-world")
    cli = read_json(cli_eval / "summary.json")
    assert result.summary["prediction_file"] == "<array>"
    cli["prediction_file"] = "<array>"
    assert result.summary == cli
    assert result.errors_text == (cli_eval / "errors.txt").read_text()
    errors = rio10.read_errors(cli_eval / "errors.txt")
    assert result.frames == errors["frames"]
    np.testing.assert_array_equal(result.dt_m, errors["dt_m"])
    np.testing.assert_array_equal(result.dr_deg, errors["dr_deg"])
    np.testing.assert_array_equal(result.dcre, errors["dcre"])
    np.testing.assert_array_equal(result.confidence, confidence)


def test_dict_and_world_to_camera_give_the_same_numbers(world, predicted, cli_eval):
    frames, matrices = predicted[:2]
    cli = read_json(cli_eval / "summary.json")["metrics"]
    as_dict = rio10.evaluate(dict(zip(frames, matrices)), data=world,
                             convention="camera-to-world")
    inverted = rio10.evaluate(np.linalg.inv(matrices), frames=frames, data=world,
                              convention="world-to-camera")
    for result in (as_dict, inverted):
        for key, value in cli.items():
            assert result.metrics[key] == pytest.approx(value, abs=1e-9), key
    assert as_dict.summary["prediction_file"] == "<dict>"


def test_arrays_and_dicts_need_an_explicit_convention(predicted):
    frames, matrices = predicted[:2]
    with pytest.raises(ValueError, match="explicit convention"):
        rio10.read_poses(matrices, frames=frames)
    with pytest.raises(ValueError, match="explicit convention"):
        rio10.read_poses(dict(zip(frames, matrices)))
    with pytest.raises(ValueError, match="kapture"):
        rio10.read_poses(matrices, frames=frames, convention="kapture")


def test_unusable_file_raises_the_cli_message(world, work):
    bad = work / "bad.txt"
    bad.write_text("seq01_02/frame-000000 1 0 0 0 0 0\nnot-a-frame 1 0 0 0 0 0 0\n")
    cli = run_cli("eval", "--data", world, "--split", "val", "--quiet", "--out", work / "bad_out",
                  bad, check=False)
    assert cli.returncode == 1
    with pytest.raises(rio10.Rio10Error) as caught:
        rio10.evaluate(bad, data=world, split="val")
    message = str(caught.value)
    assert "rio10 eval: " + message.splitlines()[0] in cli.stderr
    # The problems the CLI prints before its verdict are in the exception too.
    for line in cli.stderr.splitlines()[:-1]:
        assert line in message


def test_bad_array_row_is_named_by_its_line(world):
    rows = np.array([[1, 0, 0, 0, 0, 0, 0], [3, 0, 0, 0, 0, 0, 0]], dtype=float)
    poses = rio10.read_poses(rows, frames=["seq01_02/frame-000000", "seq01_02/frame-000001"],
                             convention="camera-to-world")
    assert not poses.usable
    assert [p["line"] for p in poses.problems if p["severity"] == "error"] == [2]
    with pytest.raises(rio10.Rio10Error, match=r"^<array> is unusable \(1 errors"):
        rio10.evaluate(rows, frames=["seq01_02/frame-000000", "seq01_02/frame-000001"],
                       data=world, convention="camera-to-world")


def test_matrix_that_is_not_rigid_raises(predicted):
    frames, matrices = predicted[:2]
    broken = matrices.copy()
    broken[1, :3, :3] *= 2
    with pytest.raises(rio10.Rio10Error, match="upper-left 3x3 block is not a rotation"):
        rio10.read_poses(broken, frames=frames, convention="camera-to-world")


def test_bad_stats_file_raises_the_cli_message(world, predicted, work):
    bad_stats = work / "bad_stats.txt"
    bad_stats.write_text("frame\tNSSD\nseq01_02/frame-000000\t0.1\n")
    cli = run_cli("eval", "--data", world, "--split", "val", "--stats", bad_stats, "--quiet",
                  "--out", work / "bad_stats_out", predicted.path, check=False)
    assert cli.returncode == 1
    with pytest.raises(rio10.Rio10Error) as caught:
        rio10.evaluate(predicted.path, data=world, split="val", stats=bad_stats)
    assert cli.stderr.strip() == "rio10 eval: " + str(caught.value)
    with pytest.raises(rio10.Rio10Error) as caught:
        rio10.read_stats(bad_stats)
    assert cli.stderr.strip() == "rio10 eval: " + str(caught.value)


def test_bad_arguments_are_value_errors(world, predicted):
    with pytest.raises(ValueError, match="split must be val or test, not 'train'"):
        rio10.evaluate(predicted.path, data=world, split="train")
    with pytest.raises(ValueError, match="unknown convention 'c2w'"):
        rio10.evaluate(predicted.path, data=world, convention="c2w")


def test_warnings_go_through_the_warnings_module(world, work):
    path = work / "normalised.txt"
    path.write_text("seq01_02/frame-000000 1.01 0 0 0 0 0 0\n")
    with pytest.warns(rio10.Rio10Warning, match="normalised"):
        rio10.read_poses(path)


def test_validate_equals_cli(world, predicted, work):
    cli = run_cli("validate", "--split", "val", "--data", world, "--json", predicted.path)
    report = rio10.validate(predicted.path, split="val", data=world)
    assert report.usable
    assert report.json == json.loads(cli.stdout)
    text = run_cli("validate", "--split", "val", "--data", world, predicted.path)
    assert report.text == text.stdout
    bad = work / "bad_validate.txt"
    bad.write_text("seq01_02/frame-000000 1 0 0 0 0 0\n")
    cli_bad = run_cli("validate", "--split", "val", "--data", world, "--json", bad, check=False)
    assert cli_bad.returncode == 1
    bad_report = rio10.validate(bad, split="val", data=world)
    assert not bad_report.usable and bad_report.json == json.loads(cli_bad.stdout)


def test_validate_numpy_array(world, predicted):
    frames, _, rows, confidence, path = predicted
    report = rio10.validate(np.hstack([rows, confidence[:, None]]), frames=frames, split="val",
                            data=world, convention="camera-to-world")
    from_file = rio10.validate(path, split="val", data=world).json
    assert report.usable
    assert report.json["file"] == "<array>"
    from_file["file"] = "<array>"
    assert report.json == from_file


def test_filters_equal_cli(stats, cli_eval):
    cli = run_cli("filters", "--stats", stats, "--errors", cli_eval / "errors.txt", "--json")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", rio10.Rio10Warning)
        from_file = rio10.filters(stats=stats, errors=cli_eval / "errors.txt")
    assert from_file["filters"] == json.loads(cli.stdout)
    counts = run_cli("filters", "--stats", stats)
    assert rio10.filters(stats=stats)["table"] == counts.stdout


def test_filters_of_an_evaluation(world, stats, predicted, cli_eval):
    evaluation = rio10.evaluate(predicted.path, data=world, stats=stats)
    cli = run_cli("filters", "--stats", stats, "--errors", cli_eval / "errors.txt", "--json",
                  "--split", "val")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the evaluated split is used, none is inferred
        assert rio10.filters(stats=stats, errors=evaluation)["filters"] == json.loads(cli.stdout)


def test_read_stats_arrays(stats):
    table = rio10.read_stats(stats, as_dataframe=False)
    lines = stats.read_text().splitlines()
    assert table.columns == tuple(lines[0].split("\t")[1:])
    assert table.frames == [line.split("\t")[0] for line in lines[1:]]
    expected = np.array([[float(v) for v in line.split("\t")[1:]] for line in lines[1:]])
    np.testing.assert_array_equal(table.values, expected)
    np.testing.assert_array_equal(table.column("VoL"), expected[:, 4])


def test_test_split_instance_images_are_rendered_where_the_cli_names_a_command(world, work):
    # The test split has no semantics/: the module renders its instance images from labels.ply
    # (as the leaderboard does), `rio10 eval` renders nothing and names the render command.
    gt = work / "world.hidden" / "test_gt.txt"
    path = work / "test_shifted.txt"
    lines = []
    for line in gt.read_text().splitlines():
        if line.startswith("#"):
            continue
        cols = line.split()
        cols[5] = repr(float(cols[5]) + 1.0)  # 1 m off: every frame fails globally
        lines.append(" ".join(cols))
    path.write_text("\n".join(lines) + "\n")
    block = rio10.evaluate(path, data=world, split="test", ground_truth=gt).summary[
        "object_aligned"]
    assert block["candidates"] > 0, block
    assert block["not_available"] is None, block
    images = block["instance_images"]
    assert images["read"] == 0 and images["rendered"] > 0, block
    assert images["rendered"] + images["ruled_out"] == block["candidates"], block
    run_cli("eval", path, "--data", world, "--split", "test", "--ground-truth", gt, "--out",
            work / "cli_test_split", "--quiet")
    cli = read_json(work / "cli_test_split" / "summary.json")["object_aligned"]
    assert cli["count"] is None and cli["instance_images"]["rendered"] == 0, cli
    assert "render them with `grep '^seq01_03/' " in cli["not_available"], cli
    assert "--what instances --semantics-names --out " in cli["not_available"], cli
