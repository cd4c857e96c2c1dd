"""Demonstrations: the synthetic generator of the paper's datasets, importers, loaders."""
