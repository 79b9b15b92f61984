"""Timing scripts that print their figures (not tests)."""
