"""The application layer: scenarios, studies, their execution and metrics.

Above the physics (:mod:`coaster_exudyn.ideal`, :mod:`coaster_exudyn.real`),
the analysis and the plotting: a scenario file runs one experiment
(:mod:`.scenario`), a study file runs a scenario over parameter axes
(:mod:`.study`) on local processes or a Dask cluster (:mod:`.execution`).
"""
