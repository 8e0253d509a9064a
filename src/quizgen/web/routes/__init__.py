"""Page routes, one module per part of the app."""
