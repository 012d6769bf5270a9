"""The batch job file: poses from files, globs and stacks, named; every mistake is one line naming file and field."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from lieshape import shapes
from lieshape.batch.manifest import parse_manifest, read_manifest
from lieshape.cli.main import main
from lieshape.errors import LieshapeError
from lieshape.io.meshes import write_mesh


@pytest.fixture
def files(tmp_path):
    V, F = shapes.bar(segments=(4, 1, 1))
    write_mesh(tmp_path / "ref.obj", V, F)
    write_mesh(tmp_path / "tgt.obj", 2.0 * V, F)
    for k in (1, 2, 10):
        write_mesh(tmp_path / f"pose{k}.obj", shapes.twist(V, 0.1 * k), F)
    np.save(tmp_path / "stack.npy", np.stack([V, V]))
    return tmp_path


def job(**over):
    data = {
        "source": {"reference": "ref.obj", "poses": ["pose*.obj", "stack.npy"]},
        "targets": [{"reference": "tgt.obj"}],
    }
    data.update(over)
    return data


def test_poses_are_listed_and_named_in_order(files):
    j = parse_manifest(job(), base=files)
    names = [p.name.replace(str(files) + "/", "") for p in j.poses]
    assert names == ["pose1.obj", "pose2.obj", "pose10.obj", "stack.npy[0]", "stack.npy[1]"]
    assert (j.method, j.block, j.dtype, j.targets[0].name) == ("lie", 16, "float64", "tgt")


def test_yaml_and_json_read_alike(files):
    import yaml

    (files / "job.yaml").write_text(yaml.safe_dump(job(block=3)))
    (files / "job.json").write_text(json.dumps(job(block=3)))
    assert read_manifest(files / "job.yaml").describe() == read_manifest(files / "job.json").describe()


@pytest.mark.parametrize(
    "over, message",
    [
        ({"method": "nope"}, "unknown method 'nope'"),
        ({"block": 0}, "'block' must be >= 1"),
        ({"dtype": "int8"}, "'dtype' must be one of"),
        ({"colour": 1}, "unknown field 'colour'"),
        ({"targets": []}, "'targets' is empty"),
        ({"targets": [{"reference": "missing.obj"}]}, "targets[0]: missing.obj: no such file"),
        ({"targets": [{"reference": "tgt.obj"}, {"reference": "tgt.obj"}]}, "two targets are named 'tgt'"),
        ({"source": {"reference": "ref.obj", "poses": "none*.obj"}}, "no files match"),
        ({"source": {"poses": "pose1.obj"}}, "source: missing 'reference'"),
    ],
)
def test_bad_manifests_are_one_error_line(files, over, message):
    with pytest.raises(LieshapeError, match=message.replace("[", r"\[").replace("(", r"\(")):
        parse_manifest(job(**over), base=files)


def test_bad_manifest_on_the_command_line_exits_2(files, capsys):
    (files / "bad.json").write_text("{not json")
    assert main(["batch", "transfer", "--manifest", str(files / "bad.json"), "-o", str(files / "o.zarr")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("lieshape: error: ") and "not valid JSON" in err[0]
    assert not (files / "o.zarr").exists()


def test_interpolate_manifest_pairs_sequences_and_t(files):
    from lieshape.batch.manifest import parse_interpolate_manifest

    data = {
        "frames": 5,
        "pairs": [{"from": "ref.obj", "to": "tgt.obj"}],
        "sequences": [{"name": "s", "meshes": "pose*.obj"}],
    }
    j = parse_interpolate_manifest(data, base=files)
    assert [p.name for p in j.pairs] == ["ref", "s-0000", "s-0001"] and j.t == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert Path(j.pairs[2].start).name == "pose2.obj" and Path(j.pairs[2].end).name == "pose10.obj"
    assert parse_interpolate_manifest({**data, "t": [0.5, 2]}, base=files).t == [0.5, 2.0]
    for bad, message in [({"method": "x"}, "unknown method"), ({"t": []}, "'t' must be"), ({"frames": 1}, ">= 2"),
                         ({"pairs": [], "sequences": []}, "no 'pairs'"),
                         ({"sequences": [{"name": "s", "meshes": "pose1.obj"}]}, "two meshes or more")]:  # fmt: skip
        with pytest.raises(LieshapeError, match=message):
            parse_interpolate_manifest({**data, **bad}, base=files)
