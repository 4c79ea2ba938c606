"""``python -m ga_nas``: the ``ga-nas`` command."""

from ga_nas.cli import main

main()
