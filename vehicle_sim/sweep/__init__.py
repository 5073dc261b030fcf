"""Sweeps: many variants of one scenario run on Dask distributed, one table row per case.

``spec`` reads and checks a sweep file and lists its cases; ``cases`` builds each case's
scenario the normal way; ``measure`` what ``analyse`` prints of a run; ``engines`` runs blocks
of cases (in-process, batch, graph); ``cluster`` the Dask client and the progress bar;
``table`` the results as Parquet; ``page`` the summary HTML; ``run`` ties them together.
"""
