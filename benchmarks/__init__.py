"""Benchmarks: stand-alone scripts (bench_*.py) and the accuracy-against-time studies (accuracy/)."""
