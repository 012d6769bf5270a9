"""Batch jobs on Dask distributed: many source poses carried onto many targets, written to a zarr store.

- ``manifest``: the job file (JSON or YAML): the source (reference and poses), the targets, the method;
- ``store``: the zarr store (one array per target, chunked by block of frames) and its completion markers;
- ``run``: the tasks (setup once per target, poses read once per block, one task per target x block) on a Dask
  client, progress, failures, resume.

Dask and zarr are imported only inside these modules, never by ``import lieshape``.
"""
