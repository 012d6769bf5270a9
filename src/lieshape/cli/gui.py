"""``lieshape gui``: deform a mesh interactively in the browser (viser); interpolation and transfer tabs."""

from __future__ import annotations

import os
import sys

from ..errors import LieshapeError
from ..registry import DEFAULT_HANDLE_WEIGHTS, HANDLE_WEIGHTS
from .options import add_method_option, add_up_option, count, examples, resolve_up, say_up_notes


def register(sub) -> None:
    p = sub.add_parser(
        "gui",
        help="interactive deformation in the browser: click handles, drag gizmos, save mesh and --handles JSON",
        description="Serve the browser app (viser) for MESH: add handles by clicking, turn and move them with the "
        "gizmo or typed values, save the posed mesh and the handles as lieshape deform --handles JSON.",
        epilog=examples("lieshape gui armadillo.obj --handles head.json --port 8081 --no-browser"),
    )
    p.add_argument("mesh", nargs="?", help="rest mesh (triangles or tetrahedra); default: a bundled bar")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1: this machine only)")
    p.add_argument("--port", type=count(), default=8080, help="port (default 8080; the next free one if taken)")
    p.add_argument(
        "--token",
        nargs="?",
        const="",
        help="require this token in the URL (http://HOST:PORT/TOKEN/); --token alone: a random one. Always on, "
        "random, when --host is not loopback",
    )
    p.add_argument("--handles", help="start with this handle set (the JSON of lieshape deform --handles)")
    add_method_option(p, "--weights", HANDLE_WEIGHTS, DEFAULT_HANDLE_WEIGHTS, "handle weights (as lieshape deform's)")
    add_up_option(p, "the mesh's up axis, also the default rotation axis of handles (a switch in the page changes it)")
    p.add_argument("--no-browser", action="store_true", help="do not open a browser tab (only print the URL)")
    p.add_argument("--repair", action="store_true", help="repair fixable mesh problems instead of refusing")
    p.set_defaults(func=cmd_gui, staged=False)  # saves from the page are written at once


def default_mesh():
    """The bundled bar (2448 faces), with its name."""
    from ..shapes import bar

    V, F = bar(segments=(48, 6, 6))
    return V, F, "bar (bundled)"


def _has_display() -> bool:
    return sys.platform in ("darwin", "win32") or bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def cmd_gui(args) -> int:
    from pathlib import Path

    from ..io.meshes import read_mesh

    if not 0 <= args.port <= 65535:
        raise LieshapeError(f"--port must be in [0, 65535], got {args.port}")
    from ..gui.guard import check_bind, new_token

    check_bind(args.host, args.port)  # before reading the mesh: a bad address is one line at once
    token = args.token
    if token == "":
        token = new_token()
    if token is not None and not token.replace("-", "").replace("_", "").isalnum():
        raise LieshapeError("--token may hold letters, digits, '-' and '_' only")
    if args.mesh:
        V, F = read_mesh(args.mesh, repair=args.repair)
        name = Path(args.mesh).name
    else:
        V, F, name = default_mesh()
    up = resolve_up(args, V, F)
    say_up_notes(args)
    from ..gui.app import GuiApp

    try:
        app = GuiApp(V, F, name=name, host=args.host, port=args.port, weights=args.weights, up=up, token=token)
    except OSError as exc:
        raise LieshapeError(f"cannot serve on {args.host}:{args.port} ({exc.strerror or exc})") from None
    try:
        if args.handles:
            app.load_handles_file(args.handles)
        print(f"lieshape gui: {name} ({len(V)} vertices, {len(F)} elements) at {app.url}  (Ctrl+C to stop)", flush=True)
        if not args.no_browser and _has_display():
            import webbrowser

            webbrowser.open(app.url)
        app.serve_forever()
    finally:
        app.stop()
    return 0
