"""Controllers for the ATMD: each module one design; `base.py` holds the interface and the registry of names."""
