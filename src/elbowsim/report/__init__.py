"""Figures, report text and the notebook runner."""
