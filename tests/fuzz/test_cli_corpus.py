"""A bad-file corpus generated in code, run through the command line's ``main()`` in-process over every command
that reads a file: each bad file is one ``lieshape: error:`` line on stderr and exit code 2, with nothing written;
bad numeric options are argparse's one line. A few good inputs succeed with finite outputs. (The subprocess
version with signals, sizes and output paths: ``tools/hostile_matrix.py``.)"""

from __future__ import annotations

import json

import numpy as np
import pytest

from lieshape.cli.main import main
from lieshape.groups.se3 import so3_exp
from lieshape.io.meshes import write_mesh
from lieshape.shapes import bar

BAD = {
    "empty": b"",
    "junk": bytes(range(256)),
    "deep": b"[" * 100_000 + b"]" * 100_000,
    "deep_object": b'{"a":' * 20_000 + b"1" + b"}" * 20_000,
    "int400": ("[" + "9" * 400 + "]").encode(),
    "int5000": ("[[" + "9" * 5000 + "]]").encode(),
    "nan": b"[[NaN, 0, 0, 0]]",
    "infinity": b"[-Infinity]",
    "overflow": b"[[1e999]]",
    "ragged": b"[[1, 2], [3]]",
    "strings": b'[["a"]]',
    "booleans": b"[[true, false]]",
    "null": b"null",
    "truncated": b'{"handles": [{"faces": [1, 2',
    "utf16": '{"handles": []}'.encode("utf-16"),
}


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    D = tmp_path_factory.mktemp("corpus")
    V, F = bar(segments=(6, 2, 2))
    write_mesh(D / "bar.obj", V, F)
    (D / "poses").mkdir()
    write_mesh(D / "poses" / "p.obj", V * 1.1, F)
    Vc, Fc = bar(segments=(4, 2, 2))
    write_mesh(D / "coarse.obj", Vc, Fc)
    keys = np.tile(np.eye(4), (3, 1, 1))
    keys[1, :3, :3] = so3_exp(np.array([0.0, 0.0, 1.0]))
    keys[2, :3, 3] = [1, 2, 3]
    np.save(D / "keys.npy", keys)
    tets = np.array([[[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]])
    np.save(D / "P.npy", tets)
    np.save(D / "Q.npy", tets * 1.3 + 0.2)
    for stem, data in BAD.items():
        for suffix in (".json", ".npy", ".cons"):
            (D / f"{stem}{suffix}").write_bytes(data)
    good = (D / "keys.npy").read_bytes()
    (D / "half.npy").write_bytes(good[: len(good) // 2])
    (D / "header.npy").write_bytes(good[:128])
    np.save(D / "zero.npy", np.zeros((0, 4, 4)))
    n = len(F)
    handle_cases = {
        "face_float": {"faces": [2.7], "translate": [0, 0, 1]},
        "face_2_70": {"faces": [2**70], "translate": [0, 0, 1]},
        "face_true": {"faces": [True], "translate": [0, 0, 1]},
        "fixed_no": {"faces": [n - 1], "fixed": "no"},
        "angle_huge": {"faces": [n - 1], "rotate": {"axis": [1, 0, 0], "angle_deg": 1e300}},
        "translate_huge": {"faces": [n - 1], "translate": [1e308, 0, 0]},
        "tangent_huge": {"faces": [n - 1], "tangent": [800.0] + [0.0] * 8},
        "every_face": {"faces": list(range(n)), "translate": [0, 0, 1]},
    }
    for name, h in handle_cases.items():
        extra = [] if name == "every_face" else [{"faces": [0], "fixed": True}]
        (D / f"h_{name}.json").write_text(json.dumps({"handles": [*extra, h]}))
    (D / "m_many.json").write_text(json.dumps({"pairs": [[0, 0], [0, 5], [7, 7]]}))
    (D / "m_many.cons").write_text("3\n0, 0\n0, 5\n7, 7\n")
    (D / "m_huge.cons").write_text(f"2\n{2**70}, 0\n1, 1\n")
    return D


SLOTS = {
    "affine interpolate": (["affine", "interpolate", "{F}.npy", "--t", "0.5", "-o", "{O}/o.npy"], ".npy"),
    "affine interpolate json": (["affine", "interpolate", "{F}.json", "--t", "0.5", "-o", "{O}/o.npy"], ".json"),
    "affine tets": (["affine", "tets", "{F}.npy", "{D}/Q.npy", "--t", "0.5", "-o", "{O}/o.npy"], ".npy"),
    "affine spline": (["affine", "spline", "{F}.json", "--samples", "4", "-o", "{O}/o.npy"], ".json"),
    "deform --handles": (["deform", "{D}/bar.obj", "--handles", "{F}.json", "-o", "{O}/o.obj"], ".json"),
    "render --scalars": (["render", "{D}/bar.obj", "--scalars", "{F}.npy", "-o", "{O}/r.png"], ".npy"),
    "render --handles": (["render", "{D}/bar.obj", "--handles", "{F}.json", "-o", "{O}/r.png"], ".json"),
    "transfer --markers": (
        [
            "transfer",
            "--source-ref",
            "{D}/bar.obj",
            "--source",
            "{D}/poses",
            "--target-ref",
            "{D}/coarse.obj",
            "--markers",
            "{F}.json",
            "-o",
            "{O}/out",
        ],
        ".json",
    ),  # fmt: skip
    "transfer --markers cons": (
        [
            "transfer",
            "--source-ref",
            "{D}/bar.obj",
            "--source",
            "{D}/poses",
            "--target-ref",
            "{D}/coarse.obj",
            "--markers",
            "{F}.cons",
            "-o",
            "{O}/out",
        ],
        ".cons",
    ),  # fmt: skip
    "batch --manifest": (["batch", "interpolate", "--manifest", "{F}.json", "-o", "{O}/s.zarr"], ".json"),
}


def _run(argv, capsys) -> tuple[int, list[str]]:
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse
        rc = exc.code
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip() and "warning" not in ln]
    return rc, err


def _one_error(argv, capsys, out_dir) -> str:
    rc, err = _run(argv, capsys)
    assert rc == 2, (argv, err)
    assert len(err) == 1 and err[0].startswith("lieshape: error: "), err
    assert not any(out_dir.iterdir()), sorted(out_dir.iterdir())  # nothing written, no temp file left
    return err[0]


@pytest.mark.parametrize("slot", sorted(SLOTS))
def test_every_bad_file_in_every_slot_is_one_error(slot, inputs, tmp_path, capsys):
    argv, _ = SLOTS[slot]
    for stem in BAD:
        out = tmp_path / stem
        out.mkdir()
        _one_error([a.format(F=inputs / stem, D=inputs, O=out) for a in argv], capsys, out)


@pytest.mark.parametrize(
    "argv, match",
    [
        (["affine", "interpolate", "{D}/half.npy", "--t", "0.5", "-o", "{O}/o.npy"], "truncated"),
        (["affine", "interpolate", "{D}/header.npy", "--t", "0.5", "-o", "{O}/o.npy"], "half.npy|header.npy"),
        (["affine", "interpolate", "{D}/zero.npy", "--t", "0.5", "-o", "{O}/o.npy"], "no values"),
        (["affine", "spline", "{D}/zero.npy", "--samples", "3", "-o", "{O}/o.npy"], "no values"),
        (["render", "{D}/bar.obj", "--scalars", "{D}/empty.npy", "-o", "{O}/r.png"], "empty or truncated"),
        (["deform", "{D}/bar.obj", "--handles", "{D}/h_face_float.json", "-o", "{O}/o.obj"], "integer"),
        (["deform", "{D}/bar.obj", "--handles", "{D}/h_face_2_70.json", "-o", "{O}/o.obj"], "2\\*\\*53"),
        (["deform", "{D}/bar.obj", "--handles", "{D}/h_face_true.json", "-o", "{O}/o.obj"], "integer"),
        (["deform", "{D}/bar.obj", "--handles", "{D}/h_fixed_no.json", "-o", "{O}/o.obj"], "true or false"),
        (["deform", "{D}/bar.obj", "--handles", "{D}/h_angle_huge.json", "-o", "{O}/o.obj"], "out of range"),
        (["deform", "{D}/bar.obj", "--handles", "{D}/h_translate_huge.json", "-o", "{O}/o.obj"], "out of range"),
        (["deform", "{D}/bar.obj", "--handles", "{D}/h_tangent_huge.json", "-o", "{O}/o.obj"], "out of range"),
        (["deform", "{D}/bar.obj", "--handles", "{D}/h_every_face.json", "-o", "{O}/o.obj"], "every vertex"),
        (["render", "{D}/bar.obj", "--handles", "{D}/h_face_float.json", "-o", "{O}/r.png"], "integer"),
        (
            [
                "transfer",
                "--source-ref",
                "{D}/bar.obj",
                "--source",
                "{D}/poses",
                "--target-ref",
                "{D}/coarse.obj",
                "--markers",
                "{D}/m_many.json",
                "-o",
                "{O}/out",
            ],
            "one-to-one",
        ),
        (
            [
                "transfer",
                "--source-ref",
                "{D}/bar.obj",
                "--source",
                "{D}/poses",
                "--target-ref",
                "{D}/coarse.obj",
                "--markers",
                "{D}/m_many.cons",
                "-o",
                "{O}/out",
            ],
            "one-to-one",
        ),
        (
            [
                "transfer",
                "--source-ref",
                "{D}/bar.obj",
                "--source",
                "{D}/poses",
                "--target-ref",
                "{D}/coarse.obj",
                "--markers",
                "{D}/m_huge.cons",
                "-o",
                "{O}/out",
            ],
            "out of range",
        ),
        (["affine", "spline", "{D}/keys.npy", "--samples", "1e15", "-o", "{O}/o.npy"], "memory"),
        (["affine", "spline", "{D}/keys.npy", "--samples", "4", "--subdivide", "60", "-o", "{O}/o.npy"], "memory"),
        (["render", "{D}/bar.obj", "-o", "{O}/r.gif", "--turntable", "1e9"], "memory"),
        (["interpolate", "{D}/bar.obj", "{D}/bar.obj", "--frames", "1e12", "-o", "{O}/out"], "memory"),
        (
            ["interpolate", "{D}/bar.obj", "{D}/bar.obj", "--frames", "1e8", "-o", "{O}/out", "--glb", "{O}/g.glb"],
            "memory",
        ),
    ],  # fmt: skip
)
def test_named_bad_inputs(argv, match, inputs, tmp_path, capsys):
    import re

    line = _one_error([a.format(D=inputs, O=tmp_path) for a in argv], capsys, tmp_path)
    assert re.search(match, line), line


NUMERIC = [
    (["affine", "spline", "{D}/keys.npy", "-o", "{O}/o.npy", "--samples"], ["99999999999999999999", "-5", "2.5"]),
    (["affine", "spline", "{D}/keys.npy", "--samples", "4", "-o", "{O}/o.npy", "--subdivide"], ["-1", "nan"]),
    (["affine", "interpolate", "{D}/keys.npy", "-o", "{O}/o.npy", "--t"], ["nan", "inf", "1e308", "x"]),
    (["affine", "tets", "{D}/P.npy", "{D}/Q.npy", "-o", "{O}/o.npy", "--t"], ["nan", "-inf", "1e300"]),
    (["interpolate", "{D}/bar.obj", "{D}/bar.obj", "-o", "{O}/out", "--frames"], ["0", "-3", "1e400"]),
    (["morph", "{D}/bar.obj", "{D}/bar.obj", "-o", "{O}/out", "--weights"], ["nan", "1e308"]),
    (
        [
            "deform",
            "{D}/bar.obj",
            "--handles",
            "{D}/h.json",
            "-o",
            "{O}/o.obj",
            "--method",
            "lie-refined",
            "--iterations",
        ],
        ["-5", "0", "1e9"],
    ),  # fmt: skip
    (["deform", "{D}/bar.obj", "--handles", "{D}/h.json", "-o", "{O}/o.obj", "--blend"], ["1.5", "nan"]),
    (["render", "{D}/bar.obj", "-o", "{O}/r.gif", "--turntable"], ["-1", "3.5"]),
    (["render", "{D}/bar.obj", "-o", "{O}/r.gif", "--fps"], ["0", "inf"]),
    (["gui", "--port"], ["99999999999999999999", "-1"]),
    (["bench", "affine", "--n"], ["0", "nan"]),
]


@pytest.mark.parametrize("argv, values", NUMERIC, ids=[" ".join(a[:2]) + " " + a[-1] for a, _ in NUMERIC])
def test_bad_numeric_options_are_argparse_errors(argv, values, inputs, tmp_path, capsys):
    for v in values:
        line = _one_error([a.format(D=inputs, O=tmp_path) for a in argv] + [v], capsys, tmp_path)
        assert "argument --" in line, line


def test_good_inputs_give_finite_outputs(inputs, tmp_path, capsys):
    for argv in (
        ["affine", "interpolate", "{D}/keys.npy", "--t", "0", "0.5", "-3", "-o", "{O}/a.npy"],
        ["affine", "tets", "{D}/P.npy", "{D}/Q.npy", "--t", "1e1", "-o", "{O}/b.npy"],
        ["affine", "spline", "{D}/keys.npy", "--samples", "1e1", "--subdivide", "2", "-o", "{O}/c.json"],
    ):
        rc, err = _run([a.format(D=inputs, O=tmp_path) for a in argv], capsys)
        assert rc == 0, err
    for name in ("a.npy", "b.npy"):
        assert np.isfinite(np.load(tmp_path / name)).all()
    c = json.loads((tmp_path / "c.json").read_text())
    assert np.isfinite(np.array(c, dtype=float)).all() and len(c) == 10
