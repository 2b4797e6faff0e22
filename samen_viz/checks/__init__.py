"""Checks of a plan: the paper's Theorem 2 (the cycloid fit and the distance to the
brachistochrone), the indirect (Pontryagin) cross-check, and the SLSQP peer of the NLP."""
