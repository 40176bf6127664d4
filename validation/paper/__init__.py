"""The paper's four problems through the FMU, and the comparison with its published tables."""
