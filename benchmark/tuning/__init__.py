"""Optuna studies over the algorithms' search spaces."""
