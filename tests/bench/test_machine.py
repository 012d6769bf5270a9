"""The machine every benchmark's figures start with (lieshape.bench.machine)."""

from __future__ import annotations

import os

from lieshape.bench import benchmark, cpu_model


def test_figures_start_with_the_machine():
    figures = benchmark("affine")(n=2000)
    keys = list(figures)
    assert keys[:4] == ["cpu", "cores", "threads", "blas_threads_default"]
    assert figures["cpu"] == cpu_model() and figures["cpu"] != "unknown"
    assert figures["cores"] == len(os.sched_getaffinity(0)) and figures["threads"] == 1
    assert figures["maps"] == 2000  # the benchmark's own figures follow
    assert keys[-1] == "peak_rss_mb" and 10 < figures["peak_rss_mb"] < 1e5
