"""The fleet: stored landings, each strut's tracked health, and ingest at scale.

``store`` keeps the fleet history (ingest, status, history) with its ``schema`` and migrations, the
tracked-health rows (``tracks``), the maintenance records (``maintenance``), ``copy`` between
databases, and ``location``, ``rows`` and ``results`` beside it; SQLite or PostgreSQL, whose
differences live in ``backends`` (the only module that imports ``sqlite3`` and ``psycopg``).
``tracking`` follows each strut's health over landings with filterpy's Kalman filter (pure),
``baseline`` makes a strut without a nominal damper relative to its first landings, ``ingest``
stores many logs at once and ``distributed`` (the only module that imports Dask) analyses them on a
cluster. Modules here may import ``gearmon.pipeline`` and the layers below it.
"""
