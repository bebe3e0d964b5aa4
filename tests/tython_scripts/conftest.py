"""The Tython scripts here are data run by tests/test_tython_pyscripts.py, not tests."""

collect_ignore_glob = ["*.py"]
