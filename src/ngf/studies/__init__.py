"""Studies: the paper's figures and parameter sweeps, built from Results."""
