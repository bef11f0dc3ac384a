"""Stability maps: `drill-sim sweep` runs the model over a grid of parameter values on Dask
distributed and judges every point as `drill-sim run` does (docs/stability_maps.md).

    spec.py     a sweep spec (base preset, axes, duration, judging) and its grid of points
    axes.py     axes from the command line or a spec file, checked field by field
    batch.py    a batch of points on the batched kernel, each judged (no Dask)
    regime.py   regime labels from the settled metrics
    store.py    the results folder: Parquet parts, one table, resume
    execute.py  Dask: the embedded LocalCluster or an existing cluster, one task per batch
    maps.py     regime maps and bifurcation diagrams from the table (marks.py: figure points)
    command.py  the `drill-sim sweep` command; bench.py: `drill-sim bench --sweep`
"""
