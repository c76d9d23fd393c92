"""``python -m mrexplore.cli``."""

from mrexplore.cli import main

main()
