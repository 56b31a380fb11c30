"""Shared test set-up: this directory is on ``sys.path`` (pytest's rootdir conftest), so the
test modules of every layer's folder import the shared helpers ``_readme`` (the README's
figures) and ``_peer_pyins`` (the pyins peer values)."""
