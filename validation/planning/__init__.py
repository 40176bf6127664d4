"""Mission planning: mission files, quasi-steady missions flown through the FMU, energy budgets."""
