"""Parametric question generators: protocol, registry, misconception catalogue, families."""
