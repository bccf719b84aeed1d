"""The ``antpath`` command.

The parser (``main``) and one module per subcommand (``commands/``).
"""
