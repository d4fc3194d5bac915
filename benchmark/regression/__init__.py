"""The regression check of `bench check`: a fixed-seed experiment against a committed reference."""
