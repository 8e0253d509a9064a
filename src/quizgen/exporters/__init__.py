"""Export formats, one module per format behind a registry."""
