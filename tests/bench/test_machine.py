"""The machine every benchmark's figures start with (lieshape.bench.machine)."""

from __future__ import annotations

import os

from lieshape.bench import benchmark, cpu_model


def test_figures_start_with_the_machine():
    figures = benchmark("affine")(n=2000)
    keys = list(figures)
    assert keys[:4] == ["cpu", "cores", "threads", "blas_threads_default"]
    assert figures["cpu"] == cpu_model() and figures["cpu"] != "unknown"
    assert figures["cores"] == len(os.sched_getaffinity(0)) and figures["threads"] == figures["cores"]
    assert figures["maps"] == 2000  # the benchmark's own figures follow
    assert keys[-1] == "peak_rss_mb" and 10 < figures["peak_rss_mb"] < 1e5
    assert benchmark("affine")(n=2000, threads=3)["threads"] == 3


def test_threads_limit_numba_and_blas_and_are_restored():
    import numba
    from threadpoolctl import threadpool_info

    from lieshape.bench.affine import _threads

    before = numba.get_num_threads()
    with _threads(1):
        assert numba.get_num_threads() == 1
        assert all(p["num_threads"] == 1 for p in threadpool_info())
    assert numba.get_num_threads() == before


def test_cli_threads_option(capsys):
    from lieshape.cli.main import main

    assert main(["bench", "affine", "--n", "500", "--threads", "1", "--json"]) == 0
    assert '"threads": 1' in capsys.readouterr().out
