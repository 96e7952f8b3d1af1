# Benchmark programs; bench/run NAME is the entry point.
