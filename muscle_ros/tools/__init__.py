"""Command-line tools (entry points in setup.py)."""
