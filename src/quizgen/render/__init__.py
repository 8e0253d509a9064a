"""Renderers at the edge: PDF (reportlab), SVG figures, HTML previews, typeset mathematics."""
