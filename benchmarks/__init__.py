"""Benchmarks of the bond-graph engine: model generators and timing scripts."""
