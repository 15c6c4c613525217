"""Sheared granular suspension engine (see ../shared/MODEL.md and README.md)."""
__version__ = "0.1.0"
