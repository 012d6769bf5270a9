"""``lieshape bench scale [--n N]``: the set-ups that grow fastest with the mesh, on the bundled bar of
(20 N, N, N) segments (4 (N^2 + 40 N^2) = 164 N^2 faces: N = 25 is 102.5k, 50 is 410k, 78 is 998k; default 25).

Figures: the ``lie-winding`` set-up (``WindingInterpolation``) of the bar twisted by 3 pi, and the bounded
biharmonic weights of two end rings (the case that failed its constraints at 410k and 1M faces before the solves
were refined, :mod:`lieshape.deform.bbw.problem`), each in seconds and microseconds per face, with the weights'
largest constraint violation. The process's peak memory (``peak_rss_mb``) covers both; run one size per process
to compare sizes.
"""

from __future__ import annotations

import time

import numpy as np

from .. import shapes


def bench_scale(n: int | None = None) -> dict:
    from ..deform.weights import bbw_dual
    from ..meshes.winding import WindingInterpolation

    n = n or 25
    V, F = shapes.bar(segments=(20 * n, n, n))
    out: dict = {"faces": len(F)}
    V1 = shapes.twist(V, 3 * np.pi, axis="z")
    t0 = time.perf_counter()
    WindingInterpolation(V, V1, F)
    out["winding_setup_s"] = s = time.perf_counter() - t0
    out["winding_setup_us_per_face"] = 1e6 * s / len(F)
    z = V[F].mean(axis=1)[:, 2]
    rings = [np.flatnonzero(np.abs(z - c) < 0.004) for c in (0.002, 3.998)]
    t0 = time.perf_counter()
    W = bbw_dual(V, F, rings)
    out["bbw_2rings_s"] = s = time.perf_counter() - t0
    out["bbw_2rings_us_per_face"] = 1e6 * s / len(F)
    out["bbw_2rings_violation"] = max(0.0, -float(W.min()), float(np.abs(W.sum(axis=1) - 1).max()))
    return out
