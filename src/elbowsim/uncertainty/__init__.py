"""Parameter uncertainty: sampled model parameters, per-draw certified solutions, bands, claim robustness,
Sobol sensitivity indices and SPM over the cycle (docs/uncertainty.md)."""
