"""Matches between two policies, and the experts' report."""
