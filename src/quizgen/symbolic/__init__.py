"""Symbolic core: safe parsing, units and numbers, Lagrangian mechanics, equivalence, sandbox.

Modules: :mod:`.parse` (text → sympy, whitelist grammar), :mod:`.numeric` (significant
figures, formatting, tolerances), :mod:`.units` (pint units, dimensional analysis),
:mod:`.mechanics` (Euler–Lagrange, compiled evaluation), :mod:`.equivalence` (are two
expressions the same?), :mod:`.sandbox` (run untrusted work under time/memory limits).
"""
