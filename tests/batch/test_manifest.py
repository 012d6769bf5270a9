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


def test_zarr_stacks_are_poses_named_by_row(files):
    """A zarr array, a zarr group of one array, and an array inside a store (one job's output as another's input):
    one pose a row, named path[i], read as written."""
    import zarr

    from lieshape.batch.manifest import load_stack

    V, _ = shapes.bar(segments=(4, 1, 1))
    S = np.stack([V, 2 * V, 3 * V])
    zarr.create_array(str(files / "a.zarr"), shape=S.shape, chunks=(2, len(V), 3), dtype="float64")[:] = S
    g = zarr.open_group(str(files / "g.zarr"), mode="w")
    g.create_array("poses", shape=S.shape, dtype="float32")[:] = S
    inner = zarr.open_group(str(files / "out.zarr"), mode="w").require_group("targets").require_group("t")
    inner.create_array("vertices", shape=S[:2].shape, dtype="float64")[:] = S[:2]
    specs = ["a.zarr", "g.zarr", "out.zarr/targets/t/vertices"]
    j = parse_manifest(job(source={"reference": "ref.obj", "poses": specs}), base=files)
    names = [p.name.replace(str(files) + "/", "") for p in j.poses]
    assert names == [f"{s}[{i}]" for s, k in zip(specs, (3, 3, 2), strict=True) for i in range(k)]
    assert np.array_equal(np.asarray(load_stack(j.poses[4].path)[1]), S[1].astype("float32"))
    zarr.open_group(str(files / "two.zarr"), mode="w").create_array("x", shape=(1, 2, 3), dtype="f8")
    zarr.open_group(str(files / "two.zarr"), mode="r+").create_array("y", shape=(1, 2, 3), dtype="f8")
    zarr.create_array(str(files / "flat.zarr"), shape=(4, 3), dtype="float64")
    for spec, message in [("two.zarr", "found 2 arrays"), ("flat.zarr", r"shape \(k, n, 3\), got \(4, 3\)")]:
        with pytest.raises(LieshapeError, match=message):
            parse_manifest(job(source={"reference": "ref.obj", "poses": spec}), base=files)


def test_outputs_are_checked_and_not_part_of_the_job(files):
    usd = {"outputs": {"usd": "usd/{name}.usdc", "up": "y", "fps": 30}}
    j = parse_manifest(job(**usd), base=files)
    assert j.outputs == {"usd": str(files / "usd/{name}.usdc"), "up": "+y", "fps": 30.0}
    assert j.describe() == parse_manifest(job(), base=files).describe()  # a store resumes with other outputs
    bad = [({"usd": "a.usd"}, "must hold {name}"), ({"usd": "{name}.abc"}, "end in .usd"),
           ({"up": "+y"}, "go with 'usd'"), ({"usd": "{name}.usd", "fps": 0}, "'fps' must be"),
           ({"usd": "{name}.usd", "up": "w"}, "'up'"), ({"glb": "x"}, "unknown field 'glb'")]  # fmt: skip
    for outputs, message in bad:
        with pytest.raises(LieshapeError, match=message):
            parse_manifest(job(outputs=outputs), base=files)
