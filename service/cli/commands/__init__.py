"""Subcommands of the ``antpath`` CLI, one module each."""
