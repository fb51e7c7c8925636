"""``python -m vtirun.cli``: the command line."""

from vtirun.cli import main

main()
