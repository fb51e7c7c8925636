"""Linear algebra the model and the solver share: banded Cholesky factors and solves."""
