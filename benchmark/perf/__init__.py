"""Throughput and cost benchmarks of the game, the algorithms and a reproduction."""
