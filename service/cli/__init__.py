"""The ``antpath`` command: the parser (``main``) and one module per subcommand
(``commands/``).
"""
