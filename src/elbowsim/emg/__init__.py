"""From Shimmer recordings to MVC-normalised EMG envelopes per cycle and participant."""
