"""Sweeps of scenarios on Dask.

The sweep file (:mod:`.spec`), running it (:mod:`.runner`), its table (:mod:`.table`) and
plot (:mod:`.plot`). Dask is imported only to run one.
"""
