"""Predictions against EMG: metrics, statistics, the paper's claims, the solver check."""
