"""Files: atomic writes, run folders, run records and ``results.csv``."""
