"""Batch analysis: the thesis' tables, statistics and figures of a batch folder."""
