"""Design tools on the vectorised model: catalogue sweeps, uncertainty bands, measured and calibrated propellers."""
