"""Design optimisation of a scenario with optuna: the study file, its metrics, the loop."""
