"""How the package's parallel numba kernels (``parallel=True``, ``prange``) are launched: fork-safe, one at a time.

numba's default threading layer on Linux without TBB is GNU OpenMP, which is not fork-safe: a process that forks
(``multiprocessing``'s default start method there) after one parallel launch has its children terminated ("fork()
called from a process already using GNU OpenMP") on their first. So, unless ``NUMBA_THREADING_LAYER`` says
otherwise, the layer is numba's ``"forksafe"`` choice (TBB when installed, else the workqueue), set here before
any launch. The workqueue is not thread-safe (two Python threads launching at once abort the process), so every
launch of the package's parallel kernels holds ``LAUNCH``: concurrent callers (the app's worker, Dask threads)
wait for each other instead. The thread count is numba's (``NUMBA_NUM_THREADS``, ``numba.set_num_threads``;
default every core).
"""

from __future__ import annotations

import os
import threading

import numba

__all__ = ["LAUNCH"]

if "NUMBA_THREADING_LAYER" not in os.environ and numba.config.THREADING_LAYER == "default":
    numba.config.THREADING_LAYER = "forksafe"  # takes effect at the first parallel launch of the process

LAUNCH = threading.RLock()  # held around every launch of a parallel kernel of this package
