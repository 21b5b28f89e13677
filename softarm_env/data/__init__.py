"""Package data: the tables the registered environments use at their defaults (``tables/*.npz``).

Written by ``scripts/ship_tables.py`` and read by :mod:`softarm_env.elastica.table_store`.
"""
