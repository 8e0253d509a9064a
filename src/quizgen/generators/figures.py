"""Renderer-neutral figures drawn from a variant's parameters (pendulum, Atwood, spring–mass,
inclined plane, particle system). Geometry only: no physics is computed here.

Figures are frozen models, so builders with scalar arguments are cached and shared."""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import lru_cache

from quizgen.domain.figure import (
    Arc,
    Arrow,
    Circle,
    Figure,
    Label,
    Line,
    Polyline,
    Primitive,
    Rect,
    Spring,
)


def _fmt(x: float, unit: str) -> str:
    return f"{x:g}\\,\\mathrm{{{unit}}}" if unit else f"{x:g}"


@lru_cache(maxsize=4096)
def pendulum(length_m: float, theta_deg: float, mass_kg: float | None = None,
             rod: bool = False) -> Figure:
    """A bob on a string at angle ``theta_deg`` from the vertical, with the angle marked.

    With ``rod`` the bob is on a light rigid rod about a pin (a string goes slack beyond
    90°); the figure grows upwards so a bob above the pivot stays inside it."""
    pivot = (3.0, 5.5)
    r = 4.0
    th = math.radians(theta_deg)
    bob = (pivot[0] + r * math.sin(th), pivot[1] - r * math.cos(th))
    # wide enough for the bob and its "mg" label beyond 48°, tall enough above the pivot
    w, h = max(6.0, bob[0] + 1.5), (10.0 if theta_deg > 90 else 6.0)
    support: Primitive = (Circle(center=pivot, radius=0.15) if rod
                          else Line(start=(1.5, 5.5), end=(4.5, 5.5), width=2.0))
    els: list[Primitive] = [
        support,
        Line(start=pivot, end=(pivot[0], pivot[1] - r), dashed=True),
        Line(start=pivot, end=bob, width=2.5) if rod else Line(start=pivot, end=bob),
        Circle(center=bob, radius=0.25, fill="#555555"),
        Arc(center=pivot, radius=1.2, start_deg=-90.0, end_deg=-90.0 + theta_deg),
        Label(at=(pivot[0] + 0.5, pivot[1] - 1.6), text=f"$\\theta_0 = {theta_deg:g}^\\circ$",
              anchor="left", size=0.8),
        Label(at=((pivot[0] + bob[0]) / 2 + 0.3, (pivot[1] + bob[1]) / 2),
              text=f"$l = {_fmt(length_m, 'm')}$", anchor="left", size=0.8),
        Arrow(start=bob, end=(bob[0], bob[1] - 1.0)),
        Label(at=(bob[0] + 0.2, bob[1] - 1.0), text="$mg$", anchor="left", size=0.8),
    ]
    if mass_kg is not None:
        els.append(Label(at=(bob[0], bob[1] + 0.45), text=f"$m = {_fmt(mass_kg, 'kg')}$",
                         anchor="above", size=0.8))
    on = " on a rigid rod" if rod else ""
    return Figure(width=w, height=h, elements=els, caption="Simple pendulum",
                  alt=f"Pendulum{on} of length {length_m:g} m displaced by {theta_deg:g} degrees.")


@lru_cache(maxsize=4096)
def atwood(m1_kg: float, m2_kg: float) -> Figure:
    """Two masses over a pulley; box sizes grow with the masses."""
    w, h = 6.0, 7.0
    c = (3.0, 6.0)
    a = 0.8
    s1 = 0.5 + 0.5 * m1_kg / max(m1_kg, m2_kg)
    s2 = 0.5 + 0.5 * m2_kg / max(m1_kg, m2_kg)
    y1, y2 = 2.0, 3.2
    els: list[Primitive] = [
        Line(start=(3.0, 6.8), end=c, width=1.5),
        Line(start=(2.0, 6.8), end=(4.0, 6.8), width=2.0),
        Circle(center=c, radius=a),
        Line(start=(c[0] - a, c[1]), end=(c[0] - a, y1 + s1)),
        Line(start=(c[0] + a, c[1]), end=(c[0] + a, y2 + s2)),
        Rect(corner=(c[0] - a - s1 / 2, y1), size=(s1, s1), fill="#dddddd"),
        Rect(corner=(c[0] + a - s2 / 2, y2), size=(s2, s2), fill="#dddddd"),
        # below its box, clear of the x arrow beside it
        Label(at=(c[0] - a, y1 - 0.2), text=f"$m_1 = {_fmt(m1_kg, 'kg')}$",
              anchor="below", size=0.8),
        Label(at=(c[0] + a + s2 / 2 + 0.15, y2 + s2 / 2), text=f"$m_2 = {_fmt(m2_kg, 'kg')}$",
              anchor="left", size=0.8),
        Arrow(start=(c[0] - a - s1 / 2 - 0.4, y1 + s1), end=(c[0] - a - s1 / 2 - 0.4, y1 + s1 - 1.0)),
        Label(at=(c[0] - a - s1 / 2 - 0.5, y1 + s1 - 0.5), text="$x$", anchor="right", size=0.8),
    ]
    return Figure(width=w, height=h, elements=els, caption="Atwood machine",
                  alt=f"Atwood machine with masses {m1_kg:g} kg and {m2_kg:g} kg over a pulley.")


@lru_cache(maxsize=4096)
def spring_mass(k_n_per_m: float, m_kg: float, amplitude_m: float | None = None) -> Figure:
    """A block on a frictionless floor attached to a wall by a spring."""
    w, h = 8.0, 3.5
    els: list[Primitive] = [
        Line(start=(0.5, 0.5), end=(0.5, 3.0), width=2.0),
        Line(start=(0.5, 0.5), end=(7.5, 0.5), width=2.0),
        Spring(start=(0.5, 1.3), end=(4.0, 1.3), coils=10),
        Rect(corner=(4.0, 0.5), size=(1.6, 1.6), fill="#dddddd"),
        Label(at=(4.8, 1.3), text=f"$m = {_fmt(m_kg, 'kg')}$", size=0.8),
        Label(at=(2.2, 1.9), text=f"$k = {_fmt(k_n_per_m, 'N/m')}$", anchor="above", size=0.8),
        Line(start=(4.0, 2.4), end=(4.0, 2.9), dashed=True),
        Arrow(start=(4.0, 2.7), end=(5.4, 2.7)),
        Label(at=(5.5, 2.7), text="$x$", anchor="left", size=0.8),
    ]
    if amplitude_m is not None:
        els.append(Label(at=(6.5, 1.3), text=f"$A = {_fmt(amplitude_m, 'm')}$", anchor="left",
                         size=0.8))
    return Figure(width=w, height=h, elements=els, caption="Spring–mass oscillator",
                  alt=f"Block of mass {m_kg:g} kg on a spring of constant {k_n_per_m:g} N/m.")


@lru_cache(maxsize=4096)
def incline(angle_deg: float, mass_kg: float | None = None, height_m: float | None = None) -> Figure:
    """A block on a frictionless incline of angle ``angle_deg``."""
    w, h = 8.0, 5.0
    a = math.radians(angle_deg)
    base = 6.5
    top = min(4.2, base * math.tan(a))
    run = top / math.tan(a)
    x0 = 7.5 - run
    els: list[Primitive] = [
        Polyline(points=[(x0, 0.5), (7.5, 0.5), (7.5, 0.5 + top)], closed=True, fill="#eeeeee"),
        Arc(center=(x0, 0.5), radius=1.0, start_deg=0.0, end_deg=angle_deg),
        Label(at=(x0 + 1.2, 0.8), text=f"$\\alpha = {angle_deg:g}^\\circ$", anchor="left",
              size=0.8),
    ]
    bx, by = x0 + 0.75 * run, 0.5 + 0.75 * top
    # the box rests on the slope: its lower corner lies on the incline, rotated about it
    corner = (bx - 0.35 * math.cos(a), by - 0.35 * math.sin(a))
    els.append(Rect(corner=corner, size=(0.7, 0.7), angle_deg=angle_deg, fill="#cccccc"))
    centre = (bx - 0.35 * math.sin(a), by + 0.35 * math.cos(a))
    els.append(Arrow(start=centre, end=(centre[0], centre[1] - 1.1)))
    els.append(Label(at=(centre[0] + 0.1, centre[1] - 1.0), text="$mg$", anchor="left", size=0.8))
    if mass_kg is not None:
        els.append(Label(at=(bx - 0.4, by + 0.9), text=f"$m = {_fmt(mass_kg, 'kg')}$",
                         anchor="above", size=0.8))
    if height_m is not None:
        els.append(Label(at=(7.7, 0.5 + top / 2), text=f"$h = {_fmt(height_m, 'm')}$",
                         anchor="left", size=0.8))
    return Figure(width=w, height=h, elements=els, caption="Inclined plane",
                  alt=f"Block on a frictionless incline at {angle_deg:g} degrees.")


def particle_system(
    points: Sequence[tuple[float, float]],
    masses: Sequence[float],
    velocities: Sequence[tuple[float, float]] | None = None,
) -> Figure:
    """Point masses in the plane (axes through the origin), optionally with velocity arrows."""
    xs = [p[0] for p in points] + [0.0]
    ys = [p[1] for p in points] + [0.0]
    lo_x, hi_x, lo_y, hi_y = min(xs) - 1, max(xs) + 1, min(ys) - 1, max(ys) + 1
    span = max(hi_x - lo_x, hi_y - lo_y)
    scale = 8.0 / span

    def tr(x: float, y: float) -> tuple[float, float]:
        return ((x - lo_x) * scale + 0.5, (y - lo_y) * scale + 0.5)

    size = 8.0 + 1.0
    els: list[Primitive] = [
        Arrow(start=tr(lo_x, 0.0), end=tr(hi_x, 0.0), width=0.8),
        Arrow(start=tr(0.0, lo_y), end=tr(0.0, hi_y), width=0.8),
        Label(at=tr(hi_x, 0.0), text="$x$", anchor="below", size=0.8),
        Label(at=tr(0.0, hi_y), text="$y$", anchor="left", size=0.8),
    ]
    for i, ((x, y), m) in enumerate(zip(points, masses, strict=True)):
        c = tr(x, y)
        els.append(Circle(center=c, radius=0.12 + 0.04 * min(m, 5.0), fill="#444444"))
        els.append(Label(at=(c[0] + 0.25, c[1] + 0.25),
                         text=f"$m_{i + 1} = {_fmt(m, 'kg')}$", anchor="left", size=0.7))
        if velocities is not None:
            vx, vy = velocities[i]
            norm = math.hypot(vx, vy) or 1.0
            els.append(Arrow(start=c, end=(c[0] + vx / norm, c[1] + vy / norm), stroke="#aa0000"))
    return Figure(width=size, height=size, elements=els, caption="System of particles",
                  alt="Point masses at " + ", ".join(f"({x:g}, {y:g}) m" for x, y in points) + ".")
