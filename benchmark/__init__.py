"""The `bench` command: play, measure and (later) reproduce the paper's experiments."""
