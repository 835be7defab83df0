"""Shipped TOML: the built-in scenarios and the paper's rule tables.

Kept free of imports, so the command line can name the built-in scenarios in its help
without loading the scenario schema.
"""

BUILTIN_SCENARIOS = ("paper", "realistic", "slack-catch")
"""The built-in scenarios, each ``<name>.toml`` in this package, by name."""
