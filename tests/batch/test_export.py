"""A batch store's arrays as USD point caches (``lieshape batch export``, the manifest's ``outputs``), read back
with pxr: the stored frames (to float32), the reference's faces, one time code a frame, the up axis; an incomplete
array is refused, naming its frames."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import zarr

from lieshape import shapes
from lieshape.cli.main import main
from lieshape.io.meshes import write_mesh
from lieshape.io.usd import read_usd

pytestmark = pytest.mark.xdist_group("batch")


def job(folder: Path, n_poses: int = 6, outputs: dict | None = None) -> Path:
    """A bar's twists (a stack) onto a scaled copy, blocks of 4; the manifest."""
    V, F = shapes.bar(segments=(6, 2, 2))
    write_mesh(folder / "ref.obj", V, F)
    write_mesh(folder / "big.obj", 1.5 * V, F)
    np.save(folder / "twists.npy", np.stack([shapes.twist(V, a) for a in np.linspace(0, 2, n_poses)]))
    data = {"block": 4, "source": {"reference": "ref.obj", "poses": "twists.npy"}}
    data |= {"targets": [{"name": "big", "reference": "big.obj"}], "outputs": outputs or {}}
    (folder / "job.json").write_text(json.dumps(data))
    return folder / "job.json"


def stored(store: Path, name: str = "targets/big") -> np.ndarray:
    return zarr.open_group(str(store), mode="r")[f"{name}/vertices"][:]


def check_stage(path: Path, want: np.ndarray, up: str, fps: float) -> None:
    from lieshape.io.gltf import surface_frames

    back = read_usd(path)
    _, F = shapes.bar(segments=(6, 2, 2))
    assert back.up_axis == up and back.codes_per_second == fps
    assert back.codes.tolist() == list(range(len(want)))
    assert np.array_equal(back.faces, surface_frames([want[0]], F)[1])
    assert np.abs(np.stack(back.frames) - want).max() <= 1e-6 * np.abs(want).max()  # float32 points


def test_manifest_outputs_and_the_export_command_write_point_caches(tmp_path, capsys):
    manifest = job(tmp_path, outputs={"usd": "usd/{name}.usda"})
    store = tmp_path / "out.zarr"
    assert main(["batch", "transfer", "--manifest", str(manifest), "-o", str(store), "--workers", "1"]) == 0
    assert f"wrote {tmp_path / 'usd/big.usda'}" in capsys.readouterr().out
    want = stored(store)
    check_stage(tmp_path / "usd/big.usda", want, "Z", 24.0)  # the bar's up axis (z), guessed
    out = tmp_path / "big.usdc"
    args = ["batch", "export", str(store), "--target", "big", "--usd", str(out), "--fps", "10", "--up", "+y"]
    assert main(args) == 0
    check_stage(out, want, "Y", 10.0)  # +y kept as it is: the stage says Y
    keys = ["batch", "export", str(store), "--target", "targets/big", "--usd", str(tmp_path / "keys.usda")]
    assert main([*keys, "--usd-blendshapes", "--up", "+z"]) == 0
    keys = read_usd(tmp_path / "keys.usda")
    assert keys.shape_names == [f"twists_{i}" for i in range(1, 6)]
    assert np.abs(np.stack(keys.frames) - want).max() <= 1e-5 * np.abs(want).max()


def test_an_incomplete_or_unknown_array_is_refused(tmp_path, capsys):
    manifest = job(tmp_path, outputs={"usd": "usd/{name}.usd"})
    S = np.load(tmp_path / "twists.npy")
    S[5, 0, 0] = np.nan  # pose 5 fails: block 1 (frames 4-5) is not complete
    np.save(tmp_path / "twists.npy", S)
    store = tmp_path / "out.zarr"
    assert main(["batch", "transfer", "--manifest", str(manifest), "-o", str(store), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert "lieshape: failed: targets/big: USD not written: " in err and "frames 4-5 are not complete" in err
    assert not (tmp_path / "usd").exists() or not list((tmp_path / "usd").iterdir())
    args = ["batch", "export", str(store), "--usd", str(tmp_path / "x.usd")]
    assert main([*args, "--target", "big"]) == 2
    assert "frames 4-5 are not complete" in capsys.readouterr().err and not (tmp_path / "x.usd").exists()
    assert main([*args, "--target", "camel"]) == 2
    assert "no array named 'camel' (the store holds targets/big)" in capsys.readouterr().err
    assert main(["batch", "export", str(tmp_path), "--target", "big", "--usd", str(tmp_path / "x.usd")]) == 2
    assert "not a store written by lieshape batch" in capsys.readouterr().err
