"""slosh: FMI co-simulation components for liquid sloshing in ship tanks."""

__version__ = "0.1.0"
