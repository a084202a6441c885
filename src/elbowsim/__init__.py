"""elbowsim: Shimmer3 EMG against static-optimisation predictions of elbow load sharing."""

__version__ = "0.1.0"
