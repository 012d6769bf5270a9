"""The hostile-input matrix of issue 15: several hundred bad (and some good) invocations of every ``lieshape``
command, each run as a subprocess with a timeout, classified by what happened.

    PYTHONPATH=src python tools/hostile_matrix.py [--jobs 2] [--timeout 60] [--only CAUSE] [--json OUT.json]

Classes:
- ``clean-error``: exit 2 or 3 with exactly one ``lieshape: error:`` line, no traceback, nothing new written;
- ``correct-acceptance``: exit 0, every written number finite, on a case that should succeed;
- ``traceback``: a Python traceback, or an exit code other than 0, 2, 3, 130;
- ``silent-nan``: exit 0 but a written .npy / .json / mesh / .glb holds NaN or inf;
- ``silent-wrong``: exit 0 on a case that must be refused (12.7 truncated, ``"fixed": "no"``, ...);
- ``false-refusal``: a clean error on a case that should succeed;
- ``partial-output``: an error (or a signal) that left new files behind (outputs, hidden temp files or folders);
- ``hang``: still running after the timeout (killed).

Causes (the issue's numbering): outputs (1), parsing (2), numbers (3), silently-wrong (4), sizes (5), signals (6).
Prints the counts per class and per cause, then every failure (traceback, silent-nan, silent-wrong, false-refusal,
partial-output, hang) with its command line and the last line of its stderr.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

FAILURES = ("traceback", "silent-nan", "silent-wrong", "false-refusal", "partial-output", "hang")
CAUSES = ("outputs", "parsing", "numbers", "silently-wrong", "sizes", "signals")
RUNNER = "import sys; from lieshape.cli.main import main; sys.exit(main())"


@dataclass
class Case:
    cause: str
    name: str
    argv: list[str]  # "{D}": the fixtures folder, "{O}": this case's own output folder
    expect: str = "error"  # "error", "ok" or "any"
    setup: list[tuple[str, str]] = field(default_factory=list)  # ("file"|"dir", path under {O}) made first
    signal_after: float | None = None  # send SIGINT / SIGTERM after this many seconds
    signum: int = signal.SIGINT


@dataclass
class Result:
    cause: str
    name: str
    command: str
    klass: str
    rc: int | None
    seconds: float
    last_line: str


# ----------------------------------------------------------------------------------------------------- fixtures


def make_fixtures(D: Path) -> None:
    """Small good inputs in ``D`` (meshes, maps, handles, markers, scalars, a manifest) and the bad files."""
    from lieshape.groups.se3 import so3_exp
    from lieshape.io.meshes import write_mesh
    from lieshape.shapes import bar, tet_bar

    V, F = bar(segments=(8, 2, 2))
    write_mesh(D / "bar.obj", V, F)
    V2 = V.copy()
    V2[:, 2] += 0.1 * V[:, 0] ** 2
    write_mesh(D / "bar2.obj", V2, F)
    (D / "poses").mkdir()
    write_mesh(D / "poses" / "p0.obj", V2, F)
    Vc, Fc = bar(segments=(6, 2, 2))
    write_mesh(D / "coarse.obj", Vc, Fc)
    Vt, T = tet_bar(segments=(4, 1, 1))
    write_mesh(D / "tet.vtu", Vt, T)
    Vt2 = Vt.copy()
    Vt2[:, 1] += 0.05 * Vt[:, 0] ** 2
    write_mesh(D / "tet2.vtu", Vt2, T)
    np.save(D / "faces_scalars.npy", np.linspace(0, 1, len(F)))

    R = so3_exp(np.array([0.0, 0.0, 1.0]))
    keys = np.tile(np.eye(4), (3, 1, 1))
    keys[1, :3, :3] = R
    keys[2, :3, 3] = [1, 2, 3]
    np.save(D / "keys.npy", keys)
    np.save(D / "maps.npy", keys[1:])
    (D / "maps.json").write_text(json.dumps(keys[1:].tolist()))
    big = keys[1:].copy()
    big[:, :3, :] *= 1e200
    np.save(D / "maps_1e200.npy", big)
    P = Vt[T[:3]]
    np.save(D / "tetsP.npy", P)
    np.save(D / "tetsQ.npy", P * 1.2 + 0.1)
    np.save(D / "zero_stack.npy", np.zeros((0, 4, 4)))
    np.save(D / "nan_maps.npy", np.full((1, 4, 4), np.nan))
    np.save(D / "complex.npy", np.ones((1, 4, 4), dtype=complex))
    np.save(D / "strings.npy", np.array(["a", "b"]))
    np.savez(D / "stack.npz", np.zeros((1, 4, 4)))

    n = len(F)
    fixed, moved = list(range(0, 8)), list(range(n - 8, n))

    def handles(name: str, second: dict, first: dict | None = None) -> None:
        h = [{"faces": fixed, **(first or {"fixed": True})}, {"faces": moved, **second}]
        (D / name).write_text(json.dumps({"handles": h}))

    handles("h.json", {"translate": [0, 0, 0.3]})
    handles("h_rot.json", {"rotate": {"axis": [1, 0, 0], "angle_deg": 540}})
    handles("h_axis_huge.json", {"rotate": {"axis": [1e308, 1e308, 0], "angle_deg": 30}})
    handles("h_angle_1e300.json", {"rotate": {"axis": [1, 0, 0], "angle_deg": 1e300}})
    handles("h_translate_1e308.json", {"translate": [1e308, 0, 0]})
    handles("h_tangent_800.json", {"tangent": [800.0] + [0.0] * 8})
    handles("h_tangent_ok.json", {"tangent": [0.1] + [0.0] * 8})
    handles("h_fixed_no.json", {"translate": [0, 0, 0.3]}, {"fixed": "no"})
    handles("h_fixed_1.json", {"translate": [0, 0, 0.3]}, {"fixed": 1})
    handles("h_matrix_1e200.json", {"matrix": (np.diag([1e200, 1e200, 1e200, 1.0])).tolist()})
    handles("h_matrix_det0.json", {"matrix": np.diag([1.0, 1.0, 0.0, 1.0]).tolist()})
    handles("h_matrix_shape.json", {"matrix": [[1, 0], [0, 1]]})
    handles("h_translate_str.json", {"translate": ["1", 0, 0]})
    handles("h_translate_bool.json", {"translate": [True, 0, 0]})
    handles("h_no_motion.json", {})
    handles("h_unknown.json", {"spin": 3})
    for name, faces in (
        ("h_face_float.json", [12.7]),
        ("h_face_2_70.json", [2**70]),
        ("h_face_neg.json", [-1]),
        ("h_face_big.json", [10**6]),
        ("h_face_str.json", ["3"]),
        ("h_face_bool.json", [True]),
        ("h_face_empty.json", []),
        ("h_face_nested.json", [[1, 2]]),
    ):
        (D / name).write_text(
            json.dumps({"handles": [{"faces": fixed, "fixed": True}, {"faces": faces, "translate": [0, 0, 1]}]})
        )
    (D / "h_every_face.json").write_text(json.dumps({"handles": [{"faces": list(range(n)), "translate": [0, 0, 1]}]}))
    (D / "h_overlap.json").write_text(
        json.dumps({"handles": [{"faces": [0, 1], "fixed": True}, {"faces": [1, 2], "fixed": True}]})
    )
    (D / "h_not_list.json").write_text(json.dumps({"handles": {"faces": [1]}}))
    (D / "h_top_list.json").write_text(json.dumps([1, 2, 3]))

    # generic bad files, each with every suffix it is read under
    bad = {
        "empty": b"",
        "junk": bytes(range(256)) * 4,
        "deep": b"[" * 100_000 + b"]" * 100_000,
        "deep_obj": b'{"a":' * 50_000 + b"1" + b"}" * 50_000,
        "int400": ("[" + "9" * 400 + "]").encode(),
        "int5000": ("[" + "9" * 5000 + "]").encode(),
        "nan_literal": b"[[NaN, 1, 2, 3]]",
        "inf_literal": b"[Infinity]",
        "overflow": b"[1e999]",
        "ragged": b"[[1, 2], [3]]",
        "strings": b'[["a", "b"]]',
        "null": b"null",
        "utf16": '{"a": 1}'.encode("utf-16"),
        "truncated": b'{"handles": [{"faces": [1, 2',
    }
    for stem, data in bad.items():
        for suffix in (".json", ".npy"):
            (D / f"bad_{stem}{suffix}").write_bytes(data)
    good = (D / "keys.npy").read_bytes()
    (D / "bad_truncated_npy.npy").write_bytes(good[: len(good) // 2])
    (D / "bad_header_only.npy").write_bytes(good[:128])
    (D / "bad_empty.npz").write_bytes(b"")
    (D / "bad_truncated.npz").write_bytes((D / "stack.npz").read_bytes()[:60])

    # markers between bar.obj (source) and coarse.obj (target)
    nv, nc = len(V), len(Vc)
    pairs = [[0, 0], [nv - 1, nc - 1], [nv // 2, nc // 2], [5, 5]]
    (D / "m.json").write_text(json.dumps({"pairs": pairs}))
    (D / "m.cons").write_text(f"{len(pairs)}\n" + "".join(f"{a}, {b}\n" for a, b in pairs))
    (D / "m_many.json").write_text(json.dumps({"pairs": [*pairs, [0, 7]]}))
    (D / "m_many.cons").write_text(f"{len(pairs) + 1}\n" + "".join(f"{a}, {b}\n" for a, b in [*pairs, [0, 7]]))
    (D / "m_2_70.json").write_text(json.dumps({"pairs": [[2**70, 0], [1, 1]]}))
    (D / "m_2_70.cons").write_text(f"2\n{2**70}, 0\n1, 1\n")
    (D / "m_float.json").write_text(json.dumps({"pairs": [[1.5, 0], [2, 2]]}))
    (D / "m_neg.cons").write_text("2\n-1, 0\n1, 1\n")
    (D / "m_count.cons").write_text("5\n1, 1\n2, 2\n")
    (D / "m_count_huge.cons").write_text("9" * 400 + "\n1, 1\n")
    (D / "m_kind.json").write_text(json.dumps({"pairs": pairs, "kind": "edge"}))
    (D / "m_range.json").write_text(json.dumps({"pairs": [[10**6, 0], [1, 1]]}))

    (D / "manifest_deep.json").write_bytes(bad["deep"])
    (D / "manifest_int.json").write_bytes(bad["int400"])
    (D / "regular_file").write_text("x")


# -------------------------------------------------------------------------------------------------------- cases


def cases() -> list[Case]:
    out: list[Case] = []

    def add(cause, name, argv, expect="error", **kw):
        out.append(Case(cause, name, argv.split() if isinstance(argv, str) else argv, expect, **kw))

    # --- 1. output paths: a file where a folder is meant, a folder where a file is meant, under a regular file
    file_outputs = {
        "affine-interpolate": "affine interpolate {D}/maps.npy --t 0.5 -o {X}.npy",
        "affine-tets": "affine tets {D}/tetsP.npy {D}/tetsQ.npy --t 0.5 -o {X}.npy",
        "affine-spline": "affine spline {D}/keys.npy --samples 5 -o {X}.npy",
        "deform": "deform {D}/bar.obj --handles {D}/h.json -o {X}.obj",
        "render": "render {D}/bar.obj -o {X}.png",
    }
    folder_outputs = {
        "interpolate": "interpolate {D}/bar.obj {D}/bar2.obj --t 0 0.5 1 -o {X}",
        "morph": "morph {D}/bar.obj {D}/bar2.obj --weights 0.5 --frames 2 -o {X}",
        "deform-frames": "deform {D}/bar.obj --handles {D}/h.json --frames 2 -o {X}",
        "transfer": "transfer --source-ref {D}/bar.obj --source {D}/poses --target-ref {D}/bar.obj -o {X}",
        "interpolate-tets": "interpolate {D}/tet.vtu {D}/tet2.vtu --t 0.5 -o {X}",
    }
    for cmd, tpl in file_outputs.items():
        add(
            "outputs",
            f"{cmd}: -o a folder",
            tpl.replace("{X}", "{O}/dir"),
            setup=[("dir", "dir.npy"), ("dir", "dir.obj"), ("dir", "dir.png")],
        )
        add("outputs", f"{cmd}: -o under a file", tpl.replace("{X}", "{O}/file/sub/out"), setup=[("file", "file")])
        add("outputs", f"{cmd}: good", tpl.replace("{X}", "{O}/out"), expect="ok")
    for cmd, tpl in folder_outputs.items():
        add("outputs", f"{cmd}: -o an existing file", tpl.replace("{X}", "{O}/file"), setup=[("file", "file")])
        add("outputs", f"{cmd}: -o under a file", tpl.replace("{X}", "{O}/file/sub"), setup=[("file", "file")])
        add(
            "outputs",
            f"{cmd}: --glb a folder",
            tpl.replace("{X}", "{O}/out") + " --glb {O}/g.glb",
            setup=[("dir", "g.glb")],
        )
        add(
            "outputs",
            f"{cmd}: --glb under a file",
            tpl.replace("{X}", "{O}/out") + " --glb {O}/file/g.glb",
            setup=[("file", "file")],
        )
        add("outputs", f"{cmd}: --glb bad suffix", tpl.replace("{X}", "{O}/out") + " --glb {O}/g.txt")
        add(
            "outputs",
            f"{cmd}: --preview a folder",
            tpl.replace("{X}", "{O}/out") + " --preview {O}/p.png",
            setup=[("dir", "p.png")],
        )
        add(
            "outputs",
            f"{cmd}: -o bad, --glb good",
            tpl.replace("{X}", "{O}/file") + " --glb {O}/g.glb",
            setup=[("file", "file")],
        )
        add("outputs", f"{cmd}: good", tpl.replace("{X}", "{O}/out"), expect="ok")
    add(
        "outputs",
        "deform: --glb a folder, -o good",
        "deform {D}/bar.obj --handles {D}/h.json -o {O}/o.obj --glb {O}/g.glb",
        setup=[("dir", "g.glb")],
    )
    add(
        "outputs",
        "deform: --weights-cache under a file",
        "deform {D}/bar.obj --handles {D}/h.json -o {O}/o.obj --weights-cache {O}/file/c",
        setup=[("file", "file")],
    )
    add(
        "outputs",
        "deform: --usd a folder",
        "deform {D}/bar.obj --handles {D}/h.json -o {O}/o.obj --usd {O}/u.usda",
        setup=[("dir", "u.usda")],
    )
    add("outputs", "render: -o bad suffix", "render {D}/bar.obj -o {O}/r.bmp")
    add("outputs", "affine compare: -o a file", "affine compare -o {O}/file", setup=[("file", "file")])
    add("outputs", "compare: -o under a file", "compare deform --quick -o {O}/file/sub", setup=[("file", "file")])
    add(
        "outputs",
        "batch: -o a file",
        "batch interpolate --manifest {D}/manifest_deep.json -o {O}/file",
        setup=[("file", "file")],
    )

    # --- 2. parsing: every bad file in every slot that reads it
    slots = {
        "affine interpolate MAPS": ("affine interpolate {F} --t 0.5 -o {O}/o.npy", (".npy", ".json")),
        "affine interpolate --to": ("affine interpolate {D}/maps.npy --to {F} --t 0.5 -o {O}/o.npy", (".npy",)),
        "affine tets P": ("affine tets {F} {D}/tetsQ.npy --t 0.5 -o {O}/o.npy", (".npy", ".json")),
        "affine spline KEYS": ("affine spline {F} --samples 5 -o {O}/o.npy", (".npy", ".json")),
        "deform --handles": ("deform {D}/bar.obj --handles {F} -o {O}/o.obj", (".json",)),
        "render --scalars": ("render {D}/bar.obj --scalars {F} -o {O}/r.png", (".npy", ".json")),
        "render --handles": ("render {D}/bar.obj --handles {F} -o {O}/r.png", (".json",)),
        "transfer --markers": (
            "transfer --source-ref {D}/bar.obj --source {D}/poses --target-ref {D}/coarse.obj --markers {F} -o {O}/out",
            (".json",),
        ),
        "batch --manifest": ("batch interpolate --manifest {F} -o {O}/s.zarr", (".json",)),
        "mesh": ("interpolate {F} {D}/bar2.obj --t 0.5 -o {O}/out", (".obj",)),
    }
    stems = ["empty", "junk", "deep", "deep_obj", "int400", "int5000", "nan_literal", "inf_literal", "overflow",
             "ragged", "strings", "null", "utf16", "truncated"]  # fmt: skip
    for slot, (tpl, suffixes) in slots.items():
        for suffix in suffixes:
            for stem in stems:
                f = f"{{D}}/bad_{stem}{suffix}"
                if suffix == ".obj":
                    f = "{O}/m.obj"
                    add("parsing", f"{slot}: {stem}", tpl.replace("{F}", f), setup=[("copy", f"bad_{stem}.json:m.obj")])
                    continue
                add("parsing", f"{slot}: {stem}{suffix}", tpl.replace("{F}", f))
    for f in ("bad_truncated_npy.npy", "bad_header_only.npy", "zero_stack.npy", "complex.npy", "strings.npy",
              "stack.npz", "nan_maps.npy", "missing.npy"):  # fmt: skip
        add("parsing", f"affine interpolate MAPS: {f}", f"affine interpolate {{D}}/{f} --t 0.5 -o {{O}}/o.npy")
        add("parsing", f"affine spline KEYS: {f}", f"affine spline {{D}}/{f} --samples 4 -o {{O}}/o.npy")
        add("parsing", f"render --scalars: {f}", f"render {{D}}/bar.obj --scalars {{D}}/{f} -o {{O}}/r.png")
    add(
        "parsing",
        "deform: handle holding every face",
        "deform {D}/bar.obj --handles {D}/h_every_face.json -o {O}/o.obj",
    )
    add("parsing", "deform: overlapping handles", "deform {D}/bar.obj --handles {D}/h_overlap.json -o {O}/o.obj")
    add("parsing", "deform: handles not a list", "deform {D}/bar.obj --handles {D}/h_not_list.json -o {O}/o.obj")
    add("parsing", "deform: top-level list", "deform {D}/bar.obj --handles {D}/h_top_list.json -o {O}/o.obj")
    add("parsing", "deform: matrix shape", "deform {D}/bar.obj --handles {D}/h_matrix_shape.json -o {O}/o.obj")
    add("parsing", "deform: matrix det 0", "deform {D}/bar.obj --handles {D}/h_matrix_det0.json -o {O}/o.obj")
    add("parsing", "deform: translate a string", "deform {D}/bar.obj --handles {D}/h_translate_str.json -o {O}/o.obj")
    add("parsing", "deform: unknown field", "deform {D}/bar.obj --handles {D}/h_unknown.json -o {O}/o.obj")
    add("parsing", "deform: no motion", "deform {D}/bar.obj --handles {D}/h_no_motion.json -o {O}/o.obj")
    for stem in ("face_2_70", "face_neg", "face_big", "face_str", "face_bool", "face_empty", "face_nested"):
        add("parsing", f"deform: {stem}", f"deform {{D}}/bar.obj --handles {{D}}/h_{stem}.json -o {{O}}/o.obj")
        add(
            "parsing", f"render --handles: {stem}", f"render {{D}}/bar.obj --handles {{D}}/h_{stem}.json -o {{O}}/r.png"
        )
    tr = "transfer --source-ref {D}/bar.obj --source {D}/poses --target-ref {D}/coarse.obj -o {O}/out --markers {D}/"
    for m in ("m_2_70.json", "m_2_70.cons", "m_float.json", "m_neg.cons", "m_count.cons", "m_count_huge.cons",
              "m_kind.json", "m_range.json"):  # fmt: skip
        add("parsing", f"transfer --markers {m}", tr + m)
    add("parsing", "transfer --markers good .json", tr + "m.json", expect="ok")
    add("parsing", "transfer --markers good .cons", tr + "m.cons", expect="ok")
    add("parsing", "batch: manifest 400-digit int", "batch deform --manifest {D}/manifest_int.json -o {O}/s.zarr")
    add(
        "parsing",
        "transfer: no poses",
        "transfer --source-ref {D}/bar.obj --source {O}/none --target-ref {D}/bar.obj -o {O}/out",
    )

    # --- 3. numbers: every numeric option with values it must refuse (and a few it must take)
    numeric = {
        "affine interpolate --t": "affine interpolate {D}/maps.npy --t {V} -o {O}/o.npy",
        "affine tets --t": "affine tets {D}/tetsP.npy {D}/tetsQ.npy --t {V} -o {O}/o.npy",
        "affine spline --samples": "affine spline {D}/keys.npy --samples {V} -o {O}/o.npy",
        "affine spline --subdivide": "affine spline {D}/keys.npy --samples 5 --subdivide {V} -o {O}/o.npy",
        "interpolate --t": "interpolate {D}/bar.obj {D}/bar2.obj --t {V} -o {O}/out",
        "interpolate --frames": "interpolate {D}/bar.obj {D}/bar2.obj --frames {V} -o {O}/out",
        "interpolate --range": "interpolate {D}/bar.obj {D}/bar2.obj --frames 2 --range 0 {V} -o {O}/out",
        "morph --weights": "morph {D}/bar.obj {D}/bar2.obj --weights {V} --frames 2 -o {O}/out",
        "morph --t": "morph {D}/bar.obj {D}/bar2.obj --weights 0.5 --t {V} -o {O}/out",
        "deform --frames": "deform {D}/bar.obj --handles {D}/h.json --frames {V} -o {O}/out",
        "deform --iterations": "deform {D}/bar.obj --handles {D}/h.json --method lie-refined --iterations {V} -o {O}/o.obj",
        "deform --components": "deform {D}/bar.obj --handles {D}/h.json --data-driven {D}/bar2.obj --components {V} -o {O}/o.obj",
        "deform --blend": "deform {D}/bar.obj --handles {D}/h.json --data-driven {D}/bar2.obj --blend {V} -o {O}/o.obj",
        "transfer --neighbours": tr + "m.json --neighbours {V}",
        "render --turntable": "render {D}/bar.obj -o {O}/r.gif --turntable {V}",
        "render --size": "render {D}/bar.obj -o {O}/r.png --size {V} 100",
        "render --view": "render {D}/bar.obj -o {O}/r.png --view {V} 0",
        "render --fps": "render {D}/bar.obj {D}/bar2.obj -o {O}/r.gif --fps {V}",
        "gui --port": "gui {D}/bar.obj --no-browser --port {V}",
        "bench --n": "bench affine --n {V}",
        "batch --workers": "batch interpolate --manifest {D}/manifest_deep.json -o {O}/s.zarr --workers {V}",
    }
    signed = ("--t", "--range", "--weights", "--view")  # real options where a negative value is meaningful
    for opt, tpl in numeric.items():
        real_opt = opt.endswith(signed) or opt.endswith(("--blend", "--fps"))
        refused = ["nan", "inf", "-inf", "1e400", "abc", "1e300"] + ([] if opt.endswith(signed) else ["-5"])
        if not real_opt:
            refused += ["99999999999999999999", "2.5", "0x10"]
        for v in refused:
            add("numbers", f"{opt} {v}", tpl.replace("{V}", v).split())
    for opt, v in (("interpolate --t", "1e6"), ("morph --weights", "1e308"),                    ("affine interpolate --t", "1e308"), ("affine tets --t", "1e308"), ("render --fps", "0"),
                   ("affine spline --samples", "2.5"), ("interpolate --frames", "0"), ("deform --blend", "1.5")):  # fmt: skip
        add("numbers", f"{opt} {v}", numeric[opt].replace("{V}", v).split())
    for opt, v in (("affine interpolate --t", "0.3"), ("affine interpolate --t", "-2"), ("affine tets --t", "1.5"),
                   ("interpolate --t", "1.5"), ("morph --weights", "2"), ("affine spline --samples", "1e1"),
                   ("render --view", "-5")):  # fmt: skip
        add("numbers", f"{opt} {v} (good)", numeric[opt].replace("{V}", v).split(), expect="ok")
    for t in ("100", "1000", "10000"):
        add(
            "numbers",
            f"affine interpolate large t={t}",
            f"affine interpolate {{D}}/maps.npy --t {t} -o {{O}}/o.npy",
            expect="any",
        )
        add(
            "numbers",
            f"interpolate --method lie --t {t}",
            f"interpolate {{D}}/bar.obj {{D}}/bar2.obj --method lie --t {t} -o {{O}}/out",
            expect="any",
        )
    add(
        "numbers",
        "lie-segmented --t 1000",
        "interpolate {D}/bar.obj {D}/bar2.obj --method lie-segmented --t 1000 -o {O}/out",
        expect="any",
    )
    add(
        "numbers",
        "affine interpolate 1e200 maps",
        "affine interpolate {D}/maps_1e200.npy --t 0.5 -o {O}/o.npy",
        expect="ok",
    )

    # --- 4. silently wrong
    sw = [
        ("face index 12.7", "deform {D}/bar.obj --handles {D}/h_face_float.json -o {O}/o.obj", "error"),
        ("render --handles face 12.7", "render {D}/bar.obj --handles {D}/h_face_float.json -o {O}/r.png", "error"),
        ('"fixed": "no"', "deform {D}/bar.obj --handles {D}/h_fixed_no.json -o {O}/o.obj", "error"),
        ('"fixed": 1', "deform {D}/bar.obj --handles {D}/h_fixed_1.json -o {O}/o.obj", "error"),
        ("translate true", "deform {D}/bar.obj --handles {D}/h_translate_bool.json -o {O}/o.obj", "error"),
        (
            "lie-refined --iterations -5",
            "deform {D}/bar.obj --handles {D}/h.json --method lie-refined --iterations -5 -o {O}/o.obj",
            "error",
        ),
        (
            "arap --iterations 0",
            "deform {D}/bar.obj --handles {D}/h.json --method arap --iterations 0 -o {O}/o.obj",
            "error",
        ),
        ("markers one source two targets .json", tr + "m_many.json", "error"),
        ("markers one source two targets .cons", tr + "m_many.cons", "error"),
        ("markers many, --allow-many-markers", tr + "m_many.json --allow-many-markers", "any"),
        ("(0, 4, 4) map stack", "affine interpolate {D}/zero_stack.npy --t 0.5 -o {O}/o.npy", "error"),
        ("(0, 4, 4) --to", "affine interpolate {D}/maps.npy --to {D}/zero_stack.npy --t 0.5 -o {O}/o.npy", "error"),
        ("(0, 4, 4) keys", "affine spline {D}/zero_stack.npy --samples 4 -o {O}/o.npy", "error"),
        ("rotation axis 1e308", "deform {D}/bar.obj --handles {D}/h_axis_huge.json -o {O}/o.obj", "ok"),
        ("rotation angle 1e300", "deform {D}/bar.obj --handles {D}/h_angle_1e300.json -o {O}/o.obj", "error"),
        ("translation 1e308", "deform {D}/bar.obj --handles {D}/h_translate_1e308.json -o {O}/o.obj", "error"),
        ("tangent of norm 800", "deform {D}/bar.obj --handles {D}/h_tangent_800.json -o {O}/o.obj", "error"),
        ("tangent small", "deform {D}/bar.obj --handles {D}/h_tangent_ok.json -o {O}/o.obj", "ok"),
        ("rotate 540 degrees", "deform {D}/bar.obj --handles {D}/h_rot.json -o {O}/o.obj", "ok"),
        ("matrix scaled 1e200", "deform {D}/bar.obj --handles {D}/h_matrix_1e200.json -o {O}/o.obj", "any"),
        ("map scaled 1e200", "affine interpolate {D}/maps_1e200.npy --t 0.5 -o {O}/o.npy", "ok"),
        ("morph weights count", "morph {D}/bar.obj {D}/bar2.obj --weights 0.5 0.5 --frames 2 -o {O}/out", "error"),
        ("interpolate different meshes", "interpolate {D}/bar.obj {D}/coarse.obj --t 0.5 -o {O}/out", "error"),
        (
            "transfer different meshes, no markers",
            "transfer --source-ref {D}/bar.obj --source {D}/poses --target-ref {D}/coarse.obj -o {O}/out",
            "error",
        ),
        ("tets: different shapes", "affine tets {D}/tetsP.npy {D}/maps.npy --t 0.5 -o {O}/o.npy", "error"),
        ("tets as maps", "affine interpolate {D}/tetsP.npy --t 0.5 -o {O}/o.npy", "error"),
    ]
    for name, argv, expect in sw:
        add("silently-wrong", name, argv, expect=expect)

    # --- 5. sizes: estimated memory over what the machine has, refused before the work
    sz = [
        ("affine spline --samples 1e8", "affine spline {D}/keys.npy --samples 1e8 -o {O}/o.npy"),
        ("affine spline --samples 100000000 .json", "affine spline {D}/keys.npy --samples 100000000 -o {O}/o.json"),
        ("affine spline --subdivide 40", "affine spline {D}/keys.npy --samples 10 --subdivide 40 -o {O}/o.npy"),
        ("affine spline --subdivide 200", "affine spline {D}/keys.npy --samples 10 --subdivide 200 -o {O}/o.npy"),
        ("render --turntable 100000", "render {D}/bar.obj -o {O}/r.gif --turntable 100000"),
        ("render --turntable 1e7", "render {D}/bar.obj -o {O}/r.mp4 --turntable 1e7"),
        ("render --size 16384 --turntable 5000", "render {D}/bar.obj -o {O}/r.gif --turntable 5000 --size 16384 16384"),
        (
            "interpolate --frames 1e9 --glb",
            "interpolate {D}/bar.obj {D}/bar2.obj --frames 1e9 -o {O}/out --glb {O}/g.glb",
        ),
        ("interpolate --frames 1e9", "interpolate {D}/bar.obj {D}/bar2.obj --frames 1e9 -o {O}/out"),
        (
            "morph --frames 1e9 --usd",
            "morph {D}/bar.obj {D}/bar2.obj --weights 1 --frames 1e9 -o {O}/out --usd {O}/u.usda",
        ),
        (
            "deform --frames 1e9 --glb",
            "deform {D}/bar.obj --handles {D}/h.json --frames 1e9 -o {O}/out --glb {O}/g.glb",
        ),
        (
            "affine interpolate 20 times",
            ["affine", "interpolate", "{D}/maps.npy", "--t", *["0.5"] * 20, "-o", "{O}/o.npy"],
        ),
    ]
    for name, argv in sz:
        add("sizes", name, argv, expect="any" if name.startswith("affine interpolate 20") else "error")

    # --- 6. signals: SIGINT / SIGTERM during a sequence: one line, no temp folder, no output left
    for signum in (signal.SIGINT, signal.SIGTERM):
        nm = signal.Signals(signum).name
        # long enough to be still writing frames when the signal comes, also on a quiet machine (~1 ms a frame)
        add("signals", f"{nm} during interpolate --frames 60000", "interpolate {D}/bar.obj {D}/bar2.obj --frames 60000 -o {O}/out",
            expect="error", signal_after=4.0, signum=signum)  # fmt: skip
        add("signals", f"{nm} during deform --frames 40000", "deform {D}/bar.obj --handles {D}/h.json --frames 40000 -o {O}/out",
            expect="error", signal_after=4.0, signum=signum)  # fmt: skip
    return out


# -------------------------------------------------------------------------------------------------------- running


def _subst(argv: list[str], D: Path, O: Path) -> list[str]:
    return [a.replace("{D}", str(D)).replace("{O}", str(O)) for a in argv]


def _listing(O: Path) -> set[str]:
    return {str(p.relative_to(O)) for p in O.rglob("*")}


def _nonfinite(path: Path) -> bool:
    """Whether a written file holds NaN / inf (or null in a JSON array); unreadable files count as fine here."""
    suffix = path.suffix.lower()
    try:
        if suffix == ".npy":
            a = np.load(path, allow_pickle=False)
            return a.dtype.kind in "fc" and not np.isfinite(a).all()
        if suffix == ".json":
            text = path.read_text()
            if path.name == "frames.json":
                return False
            return "NaN" in text or "Infinity" in text or "null" in text
        if suffix == ".glb":
            from lieshape.io.gltf import read_glb_frames

            return any(not np.isfinite(X).all() for X in read_glb_frames(path))
        if suffix in (".obj", ".off", ".ply", ".stl", ".vtu", ".vtk", ".msh", ".mesh"):
            from lieshape.io.meshes import _read_raw

            V, _ = _read_raw(path)
            return not np.isfinite(V).all()
    except Exception:
        return False
    return False


def _default_signals() -> None:
    """In the child before exec: SIGINT back to its default (a shell's background job ignores it, and Python
    keeps an ignored SIGINT ignored), so that the signal cases test lieshape, not how the matrix was started."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _env() -> dict[str, str]:
    """This process's environment with the lieshape being tested (the one imported here) first on the path, as an
    absolute folder: each case runs in its own folder."""
    import lieshape

    src = str(Path(lieshape.__file__).resolve().parents[1])
    return {**os.environ, "PYTHONPATH": os.pathsep.join([src, *filter(None, [os.environ.get("PYTHONPATH")])])}


def run_case(i: int, case: Case, D: Path, root: Path, timeout: float) -> Result:
    O = root / f"case{i:04d}"
    O.mkdir()
    for kind, rel in case.setup:
        if kind == "dir":
            (O / rel).mkdir(parents=True, exist_ok=True)
        elif kind == "file":
            (O / rel).write_text("not a folder\n")
        elif kind == "copy":
            src, dst = rel.split(":")
            shutil.copy(D / src, O / dst)
    before = _listing(O)
    argv = _subst(case.argv, D, O)
    cmd = [sys.executable, "-c", RUNNER, *argv]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=O, env=_env(),
                            start_new_session=True, preexec_fn=_default_signals)  # fmt: skip
    hung = signalled = False
    try:
        if case.signal_after is not None:
            try:
                out, err = proc.communicate(timeout=case.signal_after)
            except subprocess.TimeoutExpired:
                proc.send_signal(case.signum)
                signalled = True
                out, err = proc.communicate(timeout=timeout)
        else:
            out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        hung = True
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
    seconds = time.perf_counter() - t0
    rc = proc.returncode
    lines = [ln for ln in err.splitlines() if ln.strip()]
    errors = [ln for ln in lines if ln.startswith("lieshape: error:")]
    new = _listing(O) - before
    last = lines[-1][:200] if lines else ""
    if hung:
        klass = "hang"
    elif "Traceback (most recent call last)" in err or rc not in (0, 2, 3, 130, -signal.SIGTERM, 143):
        klass = "traceback"
    elif rc == 0:
        written = [O / p for p in new if (O / p).is_file()]
        if any(_nonfinite(p) for p in written):
            klass = "silent-nan"
        elif case.expect == "error":
            klass = "silent-wrong" if case.signal_after is None or signalled else "correct-acceptance"
        else:
            klass = "correct-acceptance"
    else:  # an error, or a signal
        if new:
            klass = "partial-output"
            last = f"left {sorted(new)[:3]}; {last}"
        elif case.signal_after is None and len(errors) != 1:
            klass = "traceback"  # not one error line: counted with the tracebacks (an unhandled report)
        elif case.expect == "ok":
            klass = "false-refusal"
        else:
            klass = "clean-error"
    shown = " ".join(a if " " not in a else repr(a) for a in argv)
    if len(shown) > 300:
        shown = shown[:300] + " ..."
    shutil.rmtree(O, ignore_errors=True)
    return Result(case.cause, case.name, "lieshape " + shown, klass, rc, round(seconds, 2), last)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2, help="cases run at once (default 2)")
    ap.add_argument("--timeout", type=float, default=90.0, help="seconds before a case counts as a hang")
    ap.add_argument("--only", choices=CAUSES, action="append", help="run only these causes")
    ap.add_argument("--match", help="run only cases whose name contains this")
    ap.add_argument("--json", metavar="OUT.json", help="also write every result as JSON")
    ap.add_argument("--list", action="store_true", help="list the cases and stop")
    args = ap.parse_args(argv)
    todo = [c for c in cases() if (not args.only or c.cause in args.only) and (not args.match or args.match in c.name)]
    if args.list:
        for c in todo:
            print(f"{c.cause:15s} {c.expect:5s} {c.name}")
        print(f"{len(todo)} cases")
        return 0
    root = Path(tempfile.mkdtemp(prefix="hostile-"))
    try:
        D = root / "fixtures"
        D.mkdir()
        make_fixtures(D)
        t0 = time.perf_counter()
        with ThreadPoolExecutor(args.jobs) as pool:
            results = list(pool.map(lambda ic: run_case(ic[0], ic[1], D, root, args.timeout), enumerate(todo)))
        wall = time.perf_counter() - t0
    finally:
        shutil.rmtree(root, ignore_errors=True)
    classes = ["clean-error", "correct-acceptance", *FAILURES]
    print(f"{len(results)} cases in {wall:.0f} s")
    print("per class: " + ", ".join(f"{k} {sum(r.klass == k for r in results)}" for k in classes))
    print(f"{'cause':15s} " + " ".join(f"{k[:12]:>12s}" for k in classes))
    for cause in CAUSES:
        row = [sum(r.klass == k and r.cause == cause for r in results) for k in classes]
        print(f"{cause:15s} " + " ".join(f"{n:12d}" for n in row))
    failures = [r for r in results if r.klass in FAILURES]
    if failures:
        print(f"\n{len(failures)} failures:")
        for r in sorted(failures, key=lambda r: (r.cause, r.klass, r.name)):
            print(
                f"  [{r.cause}] {r.klass}: {r.name}\n      {r.command}\n      rc={r.rc} {r.seconds:.1f}s: {r.last_line}"
            )
    if args.json:
        Path(args.json).write_text(
            json.dumps({"wall_seconds": wall, "results": [asdict(r) for r in results]}, indent=1)
        )
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
