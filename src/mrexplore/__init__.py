"""mrexplore: a fast, reproducible test-simulator for multi-robot exploration of 2D indoor areas."""

__version__ = "0.1.0"
