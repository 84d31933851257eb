"""One exception type for user-facing failures: the CLI prints its message on one line and exits non-zero."""


class BenchError(Exception):
    """A problem with the user's input (names, values, files) rather than a bug in the suite."""
