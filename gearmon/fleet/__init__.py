"""The fleet: stored landings, each strut's tracked health, and ingest at scale.

``store`` keeps the fleet history (one schema; SQLite or PostgreSQL, whose differences live in
``backends``, the only modules that import ``sqlite3`` and ``psycopg``), ``tracking`` follows each
strut's health over landings with filterpy's Kalman filter, ``baseline`` makes a strut without a
nominal damper relative to its first landings, and ``distributed`` (the only module that imports
Dask) analyses logs on a cluster for ``gearmon ingest``. Modules here may import
``gearmon.pipeline`` and the layers below it.
"""
