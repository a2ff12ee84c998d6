"""Scene retrieval and object re-localization from Python equal `rio10 retrieval` / `objects`."""
import json

import pytest

import rio10
from conftest import read_json, run_cli


def test_retrieval_equals_cli(world, work):
    out = work / "cli_retrieval"
    run_cli("retrieval", "--objects", world / "objects.json", "--relationships",
            world / "relationships.json", "--quiet", "--out", out)
    summary = rio10.retrieval(objects=world / "objects.json",
                              relationships=world / "relationships.json")
    assert summary == read_json(out / "summary.json")


def test_objects_equal_cli(world, work):
    annotations = world / "3RScan.json"
    predictions = work / "objects_static.txt"
    lines = ["# rescan_id instance_id qw qx qy qz tx ty tz"]
    for scene in json.loads(annotations.read_text()):
        for scan in scene.get("scans", []):
            for change in scan.get("rigid", []):
                lines.append(f"{scan['reference']} {change['instance_reference']} 1 0 0 0 0 0 0")
    predictions.write_text("\n".join(lines) + "\n")
    out = work / "cli_objects"
    run_cli("objects", "--annotations", annotations, "--predictions", predictions, "--data", world,
            "--quiet", "--out", out)
    summary = rio10.objects(annotations=annotations, predictions=predictions, data=world)
    assert summary == read_json(out / "summary.json")


def test_objects_need_centres(world):
    with pytest.raises(ValueError, match="instance centres are needed"):
        rio10.objects(annotations=world / "3RScan.json", predictions=world / "3RScan.json")
