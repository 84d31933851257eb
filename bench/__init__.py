"""The benchmark harness: engine (bench.core), reports (bench.report) and the ``bench`` command."""
