"""Research tools: Monte Carlo fault campaigns, automatic gain tuning, stability
analysis of the sampled loop and model estimation (the thesis's open problems,
Section 6)."""
