"""The lieshape tour on bundled meshes (what ``make demo`` runs), through the command line:

1. a bar twisted 540 degrees by two handles (``lieshape deform --frames``), next to lie-refined and libigl's ARAP;
2. a capsule folded 180 degrees (the "cigar" of the thesis' ch. 3), the same three methods;
3. a bar twisted 540 degrees in-betweened and extrapolated (``lieshape interpolate``, four methods);
4. the affine comparison of ch. 2 (``lieshape affine compare``).

Everything goes to OUT (default ``demo-output``): meshes, animated ``.glb`` files, pictures (``--preview`` and
``lieshape render --area-distortion``) and ``OUT/index.html``, one page (no network needed) that shows the pictures
with the numbers that matter and links the meshes and animations.

Run: .venv/bin/python examples/demo_tour.py [OUT] [--quick]   (--quick: small meshes, few frames; for the tests)
"""

from __future__ import annotations

import argparse
import contextlib
import html
import io
import json
import os
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lieshape import __version__, shapes
from lieshape.cli.main import main as lieshape
from lieshape.deform.handles import handle_targets, read_handles
from lieshape.deform.metrics import bbox_diagonal, report
from lieshape.io.meshes import read_mesh, write_mesh

T0 = time.perf_counter()


def say(message: str) -> None:
    print(f"[{time.perf_counter() - T0:6.1f} s] {message}", flush=True)


UP = "+z"  # the bundled meshes' up axis (said, so that no guess is printed); the .glb files are written y up
PLAYER_UP = "+y"  # glTF's up axis: the page's player shows the .glb files with it upward


def run(*argv, quiet: bool = True) -> float:
    """``lieshape ARGV`` in this process (its "wrote ..." lines kept back when ``quiet``); the seconds it took."""
    argv = [str(a) for a in argv]
    out = io.StringIO()
    t = time.perf_counter()
    with contextlib.redirect_stdout(out) if quiet else contextlib.nullcontext():
        rc = lieshape(argv)
    if rc != 0:
        sys.stdout.write(out.getvalue())
        raise SystemExit(f"demo_tour: `lieshape {' '.join(argv)}` failed with exit code {rc}")
    return time.perf_counter() - t


@dataclass
class Item:
    """One section of the index page; paths relative to OUT."""

    title: str
    caption: str  # HTML
    pictures: list[tuple[str, str]] = field(default_factory=list)  # (src, caption)
    links: list[tuple[str, str]] = field(default_factory=list)  # (href, label)
    table: tuple[list[str], list[list[str]]] | None = None
    seconds: float = 0.0


# --------------------------------------------------------------------------------------------------- deform


def _handles_json(path: Path, fixed, moving, rotate: dict) -> None:
    data = {
        "handles": [
            {"name": "fixed", "faces": [int(i) for i in fixed], "fixed": True},
            {"name": "moving", "faces": [int(i) for i in moving], "rotate": rotate},
        ]
    }
    path.write_text(json.dumps(data) + "\n")


def _metrics(V, X, F, handles_path: Path, seconds: float) -> dict:
    """``deform.metrics.report`` for result X, the handle targets read back from the handles file."""
    handles = read_handles(handles_path, len(F), 9, lambda el: V[np.unique(F[el])].mean(axis=0))
    verts, pos = handle_targets(V, F, [h.elements for h in handles], [h.motion for h in handles])
    return report(V, X, F, verts, pos, seconds)


def _sci(x: float) -> str:
    return "0" if x == 0 else f"{x:.1e}"


def _metric_rows(rows: list[tuple[str, dict]]) -> tuple[list[str], list[list[str]]]:
    head = ["method", "handle error (of bbox diag.)", "flipped faces", "ARAP energy", "area ratio min / max", "time"]
    body = []
    for label, r in rows:
        body.append(
            [
                label,
                _sci(r["handle_error_rel_bbox"]),
                f"{r['flipped_count']} ({r['flipped_pct']:.2f} %)",
                f"{r['arap_energy_rel']:.4f}",
                f"{r['area_ratio_min']:.3f} / {r['area_ratio_max']:.3f}",
                f"{r['time_s']:.2f} s",
            ]
        )
    return head, body


def deform_item(
    out: Path, slug: str, title: str, what: str, arap_note: str, V, F, fixed, moving, rotate, frames: int
) -> Item:
    """Rest mesh + handles -> ``lieshape deform --frames`` (lie: frames, .glb, --preview), ``--method lie-refined``
    and ``--method arap`` (the end pose), their metrics and an area-distortion picture of all three."""
    d = out / slug
    d.mkdir(parents=True, exist_ok=True)
    rest, hpath = d / "rest.obj", d / "handles.json"
    write_mesh(rest, V, F)
    _handles_json(hpath, fixed, moving, rotate)
    glb, preview = d / f"{slug}.glb", d / "lie_frames.png"
    say(f"{title}: lieshape deform --frames {frames} ({len(F)} faces, 2 handles)")
    t_lie = run("deform", rest, "--handles", hpath, "--frames", frames, "-o", d / "lie", "--glb", glb,
                "--preview", preview, "--up", UP)  # fmt: skip
    last = d / "lie" / f"frame_{frames - 1:04d}.obj"
    say(f"{title}: lieshape deform --method lie-refined, then --method arap")
    refined, arap = d / "lie_refined.obj", d / "arap.obj"
    t_ref = run("deform", rest, "--handles", hpath, "--method", "lie-refined", "-o", refined)
    t_arap = run("deform", rest, "--handles", hpath, "--method", "arap", "-o", arap)
    X_lie, X_ref, X_arap = (read_mesh(f)[0] for f in (last, refined, arap))
    lie_m = _metrics(V, X_lie, F, hpath, t_lie)
    ref_m = _metrics(V, X_ref, F, hpath, t_ref)
    arap_m = _metrics(V, X_arap, F, hpath, t_arap)
    say(f"{title}: lieshape render --area-distortion")
    area = d / "area_distortion.png"
    run("render", rest, last, refined, arap, "-o", area, "--area-distortion", rest, "--handles", hpath,
        "--titles", "rest", "lie (Alg. 1)", "lie-refined", "libigl ARAP (10 it.)", "--size", "1800", "500",
        "--up", UP)  # fmt: skip
    caption = (
        f"{what} <b>Lie (Alg. 1)</b>: handle error {_sci(lie_m['handle_error_rel_bbox'])} of the bounding-box "
        f"diagonal, {lie_m['flipped_count']} flipped faces, ARAP energy {lie_m['arap_energy_rel']:.4f}, areas "
        f"{lie_m['area_ratio_min']:.2f}&ndash;{lie_m['area_ratio_max']:.2f} of rest. <b>lie-refined</b> (3 "
        f"rotation re-estimates): {ref_m['flipped_count']} flipped, ARAP energy {ref_m['arap_energy_rel']:.4f}, "
        f"areas {ref_m['area_ratio_min']:.2f}&ndash;{ref_m['area_ratio_max']:.2f}. <b>libigl ARAP</b> (10 "
        f"iterations, the same handle vertices as hard constraints): {arap_m['flipped_count']} flipped faces, ARAP "
        f"energy {arap_m['arap_energy_rel']:.4f}, areas {arap_m['area_ratio_min']:.2f}&ndash;"
        f"{arap_m['area_ratio_max']:.2f}. {arap_note} Times include the command's setup (weights, factorisation) "
        f"and all {frames} frames for lie."
    )
    return Item(
        title=title,
        caption=caption,
        pictures=[
            (rel(preview, out), f"lieshape deform --frames {frames} --preview: 5 of the frames, handles coloured"),
            (rel(area, out), "lieshape render --area-distortion: face area over rest area (log scale)"),
        ],
        links=[
            (rel(glb, out), f"{glb.name} (animation, {frames} frames over 1 s)"),
            (rel(rest, out), "rest.obj"),
            (rel(hpath, out), "handles.json"),
            (rel(last, out), "lie result (last frame)"),
            (rel(d / "lie" / "frames.json", out), "lie frames (frames.json)"),
            (rel(refined, out), "lie_refined.obj"),
            (rel(arap, out), "arap.obj"),
        ],
        table=_metric_rows([("lie (Alg. 1)", lie_m), ("lie-refined", ref_m), ("libigl ARAP, 10 it.", arap_m)]),
        seconds=t_lie + t_ref + t_arap,
    )


def twist_540(out: Path, quick: bool) -> Item:
    V, F = shapes.bar(segments=(16, 3, 3) if quick else (40, 5, 5))
    L = V[:, 2].max()
    z = V[F].mean(axis=1)[:, 2]
    band = 1.5 * L / (16 if quick else 40)  # the end caps and the first ring of side faces (visible from above)
    rotate = {"axis": [0, 0, 1], "angle_deg": 540, "center": [0.0, 0.0, float(L)]}
    what = (
        "The top handle turns 540 degrees (one and a half turns) about the bar's axis, the bottom handle stays. The "
        "angle is kept whole: the deformer never reduces it to the short way round."
    )
    note = (
        "ARAP is given only where the handle vertices go, and there 540 degrees look like -180: it turns the bar "
        "half a turn the other way and pinches it under the top handle (with a lower ARAP energy: the energy it "
        "minimises)."
    )
    return deform_item(out, "twist540", "Bar twisted 540 degrees", what, note, V, F,
                       np.flatnonzero(z < band), np.flatnonzero(z > L - band), rotate, 9 if quick else 25)  # fmt: skip


def capsule_fold(out: Path, quick: bool) -> Item:
    V, F = shapes.capsule(rings=16, sectors=12, cap_rings=3) if quick else shapes.capsule()
    L = V[:, 2].max()
    z = V[F].mean(axis=1)[:, 2]
    rotate = {"axis": [1, 0, 0], "angle_deg": 180, "center": [0.0, 0.6, float(L / 2)]}
    what = (
        "The capsule (the &ldquo;cigar&rdquo;) folds in half: its top end turns 180 degrees about an axis beside "
        "its middle and comes down next to the fixed bottom end."
    )
    note = "ARAP, started from the rest pose, crumples the fold near the handles."
    return deform_item(out, "capsule_fold", "Capsule folded 180 degrees", what, note, V, F,
                       np.flatnonzero(z < 0.4), np.flatnonzero(z > L - 0.4), rotate, 7 if quick else 17)  # fmt: skip


# --------------------------------------------------------------------------------------------------- interpolate


def interpolation(out: Path, quick: bool) -> Item:
    d = out / "interpolate"
    d.mkdir(parents=True, exist_ok=True)
    V, F = shapes.bar(segments=(16, 3, 3) if quick else (40, 5, 5))
    theta = 3.0 * np.pi
    a, b = d / "bar.obj", d / "bar_twisted_540.obj"
    write_mesh(a, V, F)
    write_mesh(b, shapes.twist(V, theta), F)
    frames = 9 if quick else 31
    diag = bbox_diagonal(V)
    rows, pictures, links, seconds = [], [], [(rel(a, out), a.name), (rel(b, out), b.name)], 0.0
    errors = {}
    methods = (("lie-winding", "Lie, winding (default)"), ("lie-unwrap", "Lie, unwrapped"), ("lie", "Lie, principal"))
    for method, label in methods + (("linear", "linear"),):
        say(f"in-betweening: lieshape interpolate --method {method} --frames {frames} --range -0.25 1.25")
        folder, glb, preview = d / method, d / f"{method}.glb", d / f"{method}.png"
        seconds += run("interpolate", a, b, "--method", method, "--frames", frames, "--range", "-0.25", "1.25",
                       "-o", folder, "--glb", glb, "--preview", preview, "--up", UP)  # fmt: skip
        listing = json.loads((folder / "frames.json").read_text())["frames"]
        err = {}
        for entry in listing:
            with warnings.catch_warnings():  # linear blending collapses faces to zero area half way through 540
                warnings.simplefilter("ignore")  # degrees; only the vertices are compared, and repair keeps them all
                X = read_mesh(folder / entry["file"], repair=True)[0]
            err[entry["t"]] = float(np.linalg.norm(X - shapes.twist(V, entry["t"] * theta), axis=1).max() / diag)
        errors[method] = err
        worst = max(err.values())

        def at(t, err=err):
            return err[min(err, key=lambda s: abs(s - t))]

        rows.append([label, f"{100 * at(0.5):.2f} %", f"{100 * at(1.25):.2f} %", f"{100 * worst:.2f} %"])
        pictures.append((rel(preview, out), f"--method {method} (--preview: 5 of the {frames} frames)"))
        links.append((rel(glb, out), f"{glb.name} (animation)"))
        links.append((rel(folder / "frames.json", out), f"{method} frames"))
    caption = (
        "A bar and the same bar twisted 540 degrees (one and a half turns), same connectivity; t from -0.25 to 1.25 "
        "(below 0 and above 1 is extrapolation). Error: the largest vertex distance to the exact twist by t &times; "
        "540 degrees, in % of the bounding-box diagonal. lie-winding follows all one and a half turns "
        f"({100 * max(errors['lie-winding'].values()):.2f} % at worst); the unwrapped Lie path loses the branch where "
        f"the turn passes 360 degrees ({100 * max(errors['lie-unwrap'].values()):.1f} %), the principal Lie path takes "
        "each rotation the short way round (180 instead of 540 degrees at the top), and linear blending shrinks the "
        "bar in between."
    )
    head = ["method", "error at t = 0.5", "error at t = 1.25", "worst over all t"]
    return Item("Twisted bar in-betweened and extrapolated", caption, pictures, links, (head, rows), seconds)


# --------------------------------------------------------------------------------------------------- affine


def affine(out: Path) -> Item:
    say("affine comparison: lieshape affine compare -o " + str(out))
    seconds = run("affine", "compare", "-o", out, quiet=False)  # its own progress lines
    rep = json.loads((out / "report.json").read_text())
    rot = rep["planar"].get("2 rotation only", {})
    sweep = rep["sweep"]
    exists = {m: sum(1 for s in sweep if s[m]["exists"]) for m in ("lie", "alexa", "sam")}
    lie_rot = rot.get("lie", {}).get("ara", float("nan"))
    polar_rot = rot.get("polar", {}).get("ara", float("nan"))
    caption = (
        "Interpolating one 3D affine map from the identity (thesis ch. 2): the Lie-group path against polar "
        "decomposition (Shoemake &amp; Duff), Sumner, Alexa and SAM. ARA is the average relative acceleration "
        f"(0: steady). A pure rotation: ARA {lie_rot:.1e} for lie, {polar_rot:.2f} for polar. A 120 degree "
        f"rotation with growing shear: lie exists for {exists['lie']} of {len(sweep)} shears, Alexa for "
        f"{exists['alexa']} and SAM for {exists['sam']} (they need no negative real eigenvalues)."
    )
    pictures = [
        (name, label)
        for name, label in (
            ("planar.png", "planar examples (Fig. 2.2)"),
            ("sweep.png", "rotation 120 degrees with growing shear (Fig. 2.3)"),
            ("metrics.png", "ARA over the sweep"),
            ("extrapolation.png", "extrapolation"),
            ("spline.png", "keyframe spline (sec. 2.4.1)"),
        )
        if (out / name).is_file()
    ]
    links = [(n, n) for n in ("report.md", "report.json") if (out / n).is_file()]
    return Item("Affine interpolation compared (lieshape affine compare)", caption, pictures, links, None, seconds)


# --------------------------------------------------------------------------------------------------- index


def rel(path: Path, out: Path) -> str:
    return Path(os.path.relpath(path, out)).as_posix()


STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1200px; margin: 2em auto; padding: 0 1em; color: #222; }
h1 { margin-bottom: 0.2em; } h2 { margin-top: 2em; border-bottom: 1px solid #ccc; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #555; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.95em; }
td, th { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; } td:first-child { text-align: left; }
.links a { margin-right: 1.2em; } .meta { color: #666; font-size: 0.9em; }
"""


# A small WebGL player for the tour's .glb files (no library, no network): parses the glTF binary, blends the morph
# targets by the weights animation on the CPU, draws with a head light; drag to turn, wheel to zoom. Pages opened
# from file:// may not fetch the files beside them, so each .glb also goes into FILE.glb.js (base64), loaded by a
# <script> tag, which file:// allows.
VIEWER_JS = r"""
(function () {
  "use strict";
  const $ = (id) => document.getElementById(id);
  const canvas = $("glb-canvas"), pick = $("glb-pick"), info = $("glb-info"), playBtn = $("glb-play");
  const speedPick = $("glb-speed");
  const gl = canvas.getContext("webgl2") || canvas.getContext("webgl");
  if (!gl) { info.textContent = "this browser has no WebGL: open the .glb files in Blender or a glTF viewer"; return; }
  const webgl2 = typeof WebGL2RenderingContext !== "undefined" && gl instanceof WebGL2RenderingContext;
  if (!webgl2) gl.getExtension("OES_element_index_uint");
  window.LIESHAPE_GLB = window.LIESHAPE_GLB || {};

  function parseGlb(buf) {
    const dv = new DataView(buf);
    if (dv.getUint32(0, true) !== 0x46546c67) throw new Error("not a glTF binary");
    let off = 12, json = null, bin = null;
    while (off + 8 <= buf.byteLength) {
      const len = dv.getUint32(off, true), type = dv.getUint32(off + 4, true);
      const chunk = buf.slice(off + 8, off + 8 + len);
      if (type === 0x4e4f534a) json = JSON.parse(new TextDecoder().decode(chunk));
      else if (type === 0x004e4942) bin = chunk;
      off += 8 + len;
    }
    const sizes = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4 };
    const kinds = { 5126: Float32Array, 5125: Uint32Array, 5123: Uint16Array, 5121: Uint8Array };
    const acc = (i) => {
      const a = json.accessors[i], bv = json.bufferViews[a.bufferView], T = kinds[a.componentType];
      const start = (bv.byteOffset || 0) + (a.byteOffset || 0), n = a.count * sizes[a.type];
      return new T(bin.slice(start, start + n * T.BYTES_PER_ELEMENT));
    };
    const prim = json.meshes[0].primitives[0], at = prim.attributes;
    const g = { pos: acc(at.POSITION), nor: at.NORMAL !== undefined ? acc(at.NORMAL) : null, idx: acc(prim.indices) };
    g.targets = (prim.targets || []).map((t) => ({
      pos: acc(t.POSITION), nor: t.NORMAL !== undefined ? acc(t.NORMAL) : null,
    }));
    g.times = [0]; g.weights = null; g.step = false;
    if (json.animations && json.animations.length) {
      const s = json.animations[0].samplers[0];
      g.times = Array.from(acc(s.input)); g.weights = acc(s.output); g.step = s.interpolation === "STEP";
    }
    if (!g.nor) g.nor = new Float32Array(g.pos.length).fill(0);
    // one framing for every frame: the box of all frames
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    const frames = [null].concat(g.targets.map((t) => t.pos));
    for (const d of frames) for (let i = 0; i < g.pos.length; i += 3) for (let c = 0; c < 3; c++) {
      const v = g.pos[i + c] + (d ? d[i + c] : 0);
      if (v < lo[c]) lo[c] = v; if (v > hi[c]) hi[c] = v;
    }
    g.center = [0, 1, 2].map((c) => (lo[c] + hi[c]) / 2);
    g.radius = Math.max(1e-6, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2);
    return g;
  }

  function shader(type, src) {
    const s = gl.createShader(type); gl.shaderSource(s, src); gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
    return s;
  }
  const prog = gl.createProgram();
  gl.attachShader(prog, shader(gl.VERTEX_SHADER,
    "attribute vec3 p; attribute vec3 n; uniform mat4 mvp; varying vec3 vn;" +
    "void main() { vn = n; gl_Position = mvp * vec4(p, 1.0); }"));
  gl.attachShader(prog, shader(gl.FRAGMENT_SHADER,
    "precision mediump float; varying vec3 vn; uniform vec3 eye;" +
    "void main() { vec3 n = normalize(vn + vec3(1e-9)); float l = abs(dot(n, eye));" +
    " gl_FragColor = vec4(vec3(0.85, 0.78, 0.65) * (0.25 + 0.75 * l), 1.0); }"));
  gl.linkProgram(prog);
  if (!gl.getProgramParameter(prog, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(prog));
  const loc = { p: gl.getAttribLocation(prog, "p"), n: gl.getAttribLocation(prog, "n"),
    mvp: gl.getUniformLocation(prog, "mvp"), eye: gl.getUniformLocation(prog, "eye") };
  const posBuf = gl.createBuffer(), norBuf = gl.createBuffer(), idxBuf = gl.createBuffer();

  let geo = null, cur = null, curN = null, start = performance.now(), playing = true, pausedAt = 0, speed = 1;
  const view = { az: -1.05, el: 0.35, dist: 4.2 };

  function show(g) {
    geo = g; cur = new Float32Array(g.pos.length); curN = new Float32Array(g.pos.length);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, idxBuf);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, g.idx, gl.STATIC_DRAW);
    const T = g.times[g.times.length - 1];
    info.textContent = `${g.pos.length / 3} vertices, ${g.idx.length / 3} triangles, ` +
      `${g.targets.length + 1} frames over ${T.toFixed(2)} s`;
    start = performance.now(); pausedAt = 0;
  }

  function weightsAt(t) {
    const K = geo.times.length, m = geo.targets.length, w = new Float32Array(m);
    if (!geo.weights || m === 0) return w;
    let k = 0;
    while (k + 1 < K && geo.times[k + 1] <= t) k++;
    const a = k + 1 < K && !geo.step ? (t - geo.times[k]) / (geo.times[k + 1] - geo.times[k]) : 0;
    for (let j = 0; j < m; j++) {
      const w0 = geo.weights[k * m + j], w1 = k + 1 < K ? geo.weights[(k + 1) * m + j] : w0;
      w[j] = w0 + Math.min(Math.max(a, 0), 1) * (w1 - w0);
    }
    return w;
  }

  function mat(eye, c, aspect) {
    const f = [c[0] - eye[0], c[1] - eye[1], c[2] - eye[2]], fl = Math.hypot(...f);
    f.forEach((v, i) => (f[i] = v / fl));
    let s = [f[1] * U[2] - f[2] * U[1], f[2] * U[0] - f[0] * U[2], f[0] * U[1] - f[1] * U[0]]; // f x up
    const sl = Math.hypot(...s) || 1; s = s.map((v) => v / sl);
    const u = [s[1] * f[2] - s[2] * f[1], s[2] * f[0] - s[0] * f[2], s[0] * f[1] - s[1] * f[0]];
    const near = view.dist * geo.radius * 0.05, far = view.dist * geo.radius * 4;
    const fy = 1 / Math.tan((30 * Math.PI) / 360);
    const A = (far + near) / (near - far), B = (2 * far * near) / (near - far);
    const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const V = [s, u, f.map((v) => -v)], tr = [-dot(s, eye), -dot(u, eye), dot(f, eye)];
    const P = [fy / aspect, fy, A], out = new Float32Array(16); // column-major P * V
    for (let col = 0; col < 4; col++) {
      const vc = col < 3 ? [V[0][col], V[1][col], V[2][col]] : tr;
      out[col * 4 + 0] = P[0] * vc[0]; out[col * 4 + 1] = P[1] * vc[1];
      out[col * 4 + 2] = A * vc[2] + (col < 3 ? 0 : B); out[col * 4 + 3] = -vc[2];
    }
    return out;
  }

  function frame(now) {
    requestAnimationFrame(frame);
    if (!geo) return;
    const T = geo.times[geo.times.length - 1];
    const t = playing ? (((now - start) / 1000) * speed) % (T + 0.6) : pausedAt;
    if (playing) pausedAt = t;
    const w = weightsAt(Math.min(t, T));
    cur.set(geo.pos); curN.set(geo.nor);
    for (let j = 0; j < w.length; j++) {
      if (Math.abs(w[j]) < 1e-7) continue;
      const d = geo.targets[j].pos, dn = geo.targets[j].nor;
      for (let i = 0; i < cur.length; i++) cur[i] += w[j] * d[i];
      if (dn) for (let i = 0; i < cur.length; i++) curN[i] += w[j] * dn[i];
    }
    const W = canvas.clientWidth, H = canvas.clientHeight;
    if (canvas.width !== W || canvas.height !== H) { canvas.width = W; canvas.height = H; }
    gl.viewport(0, 0, W, H); gl.clearColor(1, 1, 1, 1); gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST); gl.useProgram(prog);
    const a = Math.cos(view.el) * Math.cos(view.az), b = Math.cos(view.el) * Math.sin(view.az), c = Math.sin(view.el);
    const dir = [0, 1, 2].map((i) => a * E1[i] + b * E2[i] + c * U[i]); // about the up axis U
    const eye = dir.map((v, i) => geo.center[i] + view.dist * geo.radius * v);
    gl.uniformMatrix4fv(loc.mvp, false, mat(eye, geo.center, W / H)); gl.uniform3fv(loc.eye, dir);
    gl.bindBuffer(gl.ARRAY_BUFFER, posBuf); gl.bufferData(gl.ARRAY_BUFFER, cur, gl.DYNAMIC_DRAW);
    gl.enableVertexAttribArray(loc.p); gl.vertexAttribPointer(loc.p, 3, gl.FLOAT, false, 0, 0);
    gl.bindBuffer(gl.ARRAY_BUFFER, norBuf); gl.bufferData(gl.ARRAY_BUFFER, curN, gl.DYNAMIC_DRAW);
    gl.enableVertexAttribArray(loc.n); gl.vertexAttribPointer(loc.n, 3, gl.FLOAT, false, 0, 0);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, idxBuf);
    const big = geo.idx instanceof Uint32Array;
    gl.drawElements(gl.TRIANGLES, geo.idx.length, big ? gl.UNSIGNED_INT : gl.UNSIGNED_SHORT, 0);
    canvas.dataset.drawn = String(Number(canvas.dataset.drawn || 0) + 1);
  }

  function load(href) {
    const ready = () => {
      const b64 = window.LIESHAPE_GLB[href], raw = atob(b64), bytes = new Uint8Array(raw.length);
      for (let i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);
      try {
        show(parseGlb(bytes.buffer));
        canvas.dataset.shown = href;
      } catch (e) {
        info.textContent = `${href}: ${e.message}`;
      }
    };
    if (window.LIESHAPE_GLB[href]) return ready();
    info.textContent = `loading ${href} ...`;
    const s = document.createElement("script");
    s.src = pick.selectedOptions[0].dataset.js;
    s.onload = ready;
    s.onerror = () => (info.textContent = `cannot load ${s.src}`);
    document.head.appendChild(s);
  }

  let drag = null;
  canvas.addEventListener("pointerdown", (e) => {
    drag = [e.clientX, e.clientY];
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener("pointerup", () => (drag = null));
  canvas.addEventListener("pointermove", (e) => {
    if (!drag) return;
    view.az -= (e.clientX - drag[0]) * 0.01;
    view.el = Math.max(-1.5, Math.min(1.5, view.el + (e.clientY - drag[1]) * 0.01));
    drag = [e.clientX, e.clientY];
  });
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    view.dist = Math.max(1.2, Math.min(20, view.dist * Math.exp(e.deltaY * 0.001)));
  }, { passive: false });
  playBtn.addEventListener("click", () => {
    playing = !playing; playBtn.textContent = playing ? "pause" : "play";
    if (playing) start = performance.now() - (pausedAt * 1000) / speed;
  });
  speedPick.addEventListener("change", () => {
    speed = Number(speedPick.value) || 1;
    start = performance.now() - (pausedAt * 1000) / speed;
  });
  pick.addEventListener("change", () => load(pick.value));
  load(pick.value);
  requestAnimationFrame(frame);
})();
"""


def write_viewer_data(out: Path, glbs: list[str]) -> list[tuple[str, str]]:
    """``(href, script)`` per .glb: its bytes as base64 in ``FILE.glb.js`` for the page's player."""
    import base64

    pairs = []
    for href in glbs:
        script = href + ".js"
        data = base64.b64encode((out / href).read_bytes()).decode("ascii")
        text = (
            f'window.LIESHAPE_GLB = window.LIESHAPE_GLB || {{}};\nwindow.LIESHAPE_GLB[{json.dumps(href)}] = "{data}";\n'
        )
        tmp = out / (script + ".tmp")
        tmp.write_text(text, encoding="ascii")
        os.replace(tmp, out / script)
        pairs.append((href, script))
    return pairs


def player_basis(up: str) -> str:
    """The player's camera frame for up axis ``up`` as JavaScript constants ``E1, E2, U`` (the images of x, y, z
    under ``io.up_axis.rotation("+z", up)``): the camera turns about U, and y-up files converted from z-up meshes
    look as the z-up meshes did."""
    from lieshape.io.up_axis import rotation

    R = rotation("+z", up)
    e1, e2, u = ([float(x) for x in R[:, j]] for j in range(3))
    return f"const E1 = {json.dumps(e1)}, E2 = {json.dumps(e2)}, U = {json.dumps(u)};\n"


def _viewer(out: Path, items: list[Item]) -> list[str]:
    glbs = [(href, f"{it.title}: {label}") for it in items for href, label in it.links if href.endswith(".glb")]
    if not glbs:
        return []
    scripts = dict(write_viewer_data(out, [h for h, _ in glbs]))
    esc = html.escape
    options = "".join(
        f'<option value="{esc(h)}" data-js="{esc(scripts[h])}">{esc(label)}</option>' for h, label in glbs
    )
    return [
        '<h2 id="player">The animations, played here</h2>',
        "<p>The <code>.glb</code> files of this page, drawn by a small WebGL player in the page itself (no network). "
        "Drag to turn, wheel to zoom.</p>",
        f'<p><select id="glb-pick">{options}</select> <button id="glb-play">pause</button> '
        '<select id="glb-speed"><option value="1">1 &times;</option><option value="0.5">0.5 &times;</option>'
        '<option value="0.25">0.25 &times;</option><option value="0.1">0.1 &times;</option></select> '
        '<span id="glb-info" class="meta"></span></p>',
        '<canvas id="glb-canvas" style="width: 100%; height: 520px; border: 1px solid #ddd; touch-action: none">'
        "</canvas>",
        f"<script>{player_basis(PLAYER_UP)}{VIEWER_JS}</script>",
    ]


def write_index(out: Path, items: list[Item], quick: bool, total: float) -> Path:
    esc = html.escape
    parts = [
        "<!doctype html>",
        '<html lang="en"><head><meta charset="utf-8"><title>lieshape tour</title>',
        f"<style>{STYLE}</style></head><body>",
        "<h1>lieshape tour</h1>",
        f'<p class="meta">lieshape {esc(__version__)}, written by <code>examples/demo_tour.py'
        f"{' --quick' if quick else ''}</code> in {total:.0f} s. The <code>.glb</code> files are animated glTF "
        "(morph targets): they play in Blender (File &rsaquo; Import &rsaquo; glTF) and any glTF viewer, written y up "
        "as glTF means (the meshes are z up; Blender shows them upright). The meshes are OBJ.</p>",
        "<ul>"
        + "".join(f'<li><a href="#item{i}">{esc(it.title)}</a></li>' for i, it in enumerate(items))
        + '<li><a href="#player">The animations, played here</a></li></ul>',
    ]
    for i, it in enumerate(items):
        parts.append(f'<h2 id="item{i}">{esc(it.title)}</h2>')
        parts.append(f"<p>{it.caption}</p>")
        if it.table:
            head, body = it.table
            parts.append("<table><tr>" + "".join(f"<th>{esc(h)}</th>" for h in head) + "</tr>")
            parts.extend("<tr>" + "".join(f"<td>{esc(c)}</td>" for c in row) + "</tr>" for row in body)
            parts.append("</table>")
        for src, cap in it.pictures:
            parts.append(
                f'<figure><a href="{esc(src)}"><img src="{esc(src)}" alt="{esc(cap)}" loading="lazy"></a>'
                f"<figcaption>{esc(cap)}</figcaption></figure>"
            )
        if it.links:
            parts.append(
                '<p class="links">Files: '
                + " ".join(f'<a href="{esc(href)}">{esc(label)}</a>' for href, label in it.links)
                + "</p>"
            )
        parts.append(f'<p class="meta">{it.seconds:.1f} s of lieshape commands.</p>')
    parts.extend(_viewer(out, items))
    parts.append("</body></html>\n")
    index = out / "index.html"
    tmp = out / ".index.html.tmp"
    tmp.write_text("\n".join(parts), encoding="utf-8")
    os.replace(tmp, index)
    return index


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", default="demo-output", help="output folder (default demo-output)")
    ap.add_argument("--quick", action="store_true", help="small meshes and few frames (for the tests)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    say(f"lieshape tour{' (quick)' if args.quick else ''} into {out}/")
    items = [twist_540(out, args.quick), capsule_fold(out, args.quick), interpolation(out, args.quick), affine(out)]
    index = write_index(out, items, args.quick, time.perf_counter() - T0)
    say(f"done: open {index}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
