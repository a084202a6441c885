"""Static optimisation: the problem, the criteria and the solvers."""
