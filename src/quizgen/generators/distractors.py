"""The misconception catalogue: every wrong MCQ option names the error it models.

A generator proposes *candidates* (a wrong value or expression plus a catalogue name);
:mod:`quizgen.generators.options` keeps the valid ones and attaches the catalogue's feedback.
``near-miss`` is the documented last resort when the catalogue cannot fill an option set:
the key scaled by a fixed ladder of factors (see :data:`NEAR_MISS_FACTORS`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Misconception:
    """A named, documented error. ``feedback_template`` may use ``{key}`` and ``{shown}``."""

    name: str
    title: str
    description: str
    feedback_template: str

    def feedback(self, **values: Any) -> str:
        try:
            return self.feedback_template.format(**values)
        except (KeyError, IndexError, ValueError):
            return self.feedback_template


_ENTRIES: tuple[Misconception, ...] = (
    Misconception(
        "sum-for-difference",
        "Sum instead of difference",
        "Adds two quantities that must be subtracted, e.g. (m1 + m2) for (m1 − m2) in an Atwood machine.",
        "Two quantities that must be subtracted were added.",
    ),
    Misconception(
        "forgot-2pi",
        "Forgot the factor 2π",
        "Confuses angular frequency with frequency or drops 2π in T = 2π/ω.",
        "Remember T = 2π/ω and f = ω/2π; the factor 2π was dropped.",
    ),
    Misconception(
        "inverted-ratio",
        "Inverted ratio",
        "Writes l/g for g/l, m/k for k/m, or the reciprocal of a mass ratio.",
        "The ratio is upside down; check the dimensions of each side.",
    ),
    Misconception(
        "sign-of-V-in-L",
        "Lagrangian written as T + V",
        "Adds the potential energy in the Lagrangian instead of subtracting it (L = T − V).",
        "The Lagrangian is L = T − V; T + V is the total energy.",
    ),
    Misconception(
        "dropped-dot",
        "Dropped a time derivative",
        "Writes θ for θ̈ or ẋ for ẍ (or θ for θ̇ in the kinetic energy).",
        "A time derivative was dropped: a coordinate stands where its velocity or acceleration belongs.",
    ),
    Misconception(
        "sin-cos-swap",
        "sin ↔ cos swapped",
        "Uses cos where sin is needed (or the reverse), e.g. the restoring torque of a pendulum.",
        "sin and cos are swapped; draw the components on the figure.",
    ),
    Misconception(
        "degrees-for-radians",
        "Degrees used as radians",
        "Feeds an angle in degrees into a formula that needs radians (or the reverse).",
        "An angle given in degrees was used as if it were in radians (or the reverse).",
    ),
    Misconception(
        "wrong-power",
        "Wrong power",
        "Squares instead of taking a square root (or the reverse), or uses v for v².",
        "The power is wrong; check the units of the result.",
    ),
    Misconception(
        "unit-prefix-slip",
        "Unit-prefix slip",
        "Treats grams as kilograms or centimetres as metres: the result is off by 10^±3 or 10^±2.",
        "Convert every quantity to SI base units (kg, m, s) before substituting.",
    ),
    Misconception(
        "missing-half",
        "Missing factor ½",
        "Drops the ½ in ½mv² or ½kx².",
        "A factor ½ is missing.",
    ),
    Misconception(
        "doubled",
        "Doubled",
        "Counts a contribution twice (e.g. a factor 2 too many).",
        "This value is twice the correct one; a term was counted twice.",
    ),
    Misconception(
        "forgot-gravity-component",
        "Wrong component of gravity",
        "On an incline uses g cos α instead of g sin α along the slope (or the full g).",
        "Only the component of gravity along the motion counts, not the full weight.",
    ),
    Misconception(
        "wrong-sign",
        "Wrong sign",
        "Gets the sign (direction) of a term or of the result wrong.",
        "The sign is wrong; fix a positive direction and keep to it.",
    ),
    Misconception(
        "r-cross-p-order",
        "Cross product in the wrong order",
        "Computes p × r (or F × r) instead of r × p (r × F): the result has the opposite sign.",
        "L = r × p and τ = r × F: the position vector comes first; p × r = −(r × p).",
    ),
    Misconception(
        "torque-r-cross-p",
        "Torque taken as r × p",
        "Uses τ = r × p (the seed chapter's own typo) instead of τ = r × F.",
        "Torque is τ = r × F = dL/dt; r × p is the angular momentum.",
    ),
    Misconception(
        "small-angle-used-at-large-amplitude",
        "Small-angle formula at large amplitude",
        "Uses T = 2π√(l/g) although the amplitude is too large for sin θ ≈ θ.",
        "At this amplitude sin θ ≈ θ fails; the exact period is 4√(l/g) K(sin²(θ₀/2)).",
    ),
    Misconception(
        "period-for-frequency",
        "Period, frequency and angular frequency confused",
        "Gives T for f, f for ω, or ω for T.",
        "T = 2π/ω and f = 1/T = ω/2π are different quantities.",
    ),
    Misconception(
        "mass-not-weighted",
        "Unweighted average",
        "Averages positions (or velocities) without weighting by mass.",
        "Each value must be weighted by its mass (Σmᵢxᵢ / Σmᵢ), not simply averaged.",
    ),
    Misconception(
        "momentum-not-vector",
        "Momentum added as a scalar",
        "Adds speeds or momentum magnitudes ignoring their directions.",
        "Momentum is a vector: opposite velocities carry opposite signs.",
    ),
    Misconception(
        "3N-plus-k",
        "Constraints added, not subtracted",
        "Counts degrees of freedom as 3N + k (or ignores the constraints).",
        "Each independent holonomic constraint removes one degree of freedom: subtract the "
        "constraints from the number of free coordinates, do not add them.",
    ),
    Misconception(
        "rigid-body-3-dof",
        "Rigid body given 3 degrees of freedom",
        "Treats a rigid body like a point particle (3 degrees of freedom) instead of 6.",
        "A free rigid body has 6 degrees of freedom: 3 of translation and 3 of rotation.",
    ),
    Misconception(
        "velocity-dependent-means-nonconservative",
        "Velocity dependence confused with path dependence",
        "Judges a force by whether it depends on velocity instead of testing curl F = 0.",
        "For a position-dependent force on a simply connected domain, F is conservative exactly when ∇ × F = 0.",
    ),
    Misconception(
        "holonomic-vs-scleronomous",
        "Holonomic/scleronomous confused",
        "Mixes the two classifications: holonomic (an equation of coordinates) vs scleronomous (no explicit time).",
        "Holonomic vs non-holonomic asks whether the constraint is an equation f(r, t) = 0; scleronomous vs rheonomous asks whether t appears explicitly.",
    ),
    Misconception(
        "potential-gradient-sign",
        "F = +∇V",
        "Takes the force as +∇V instead of −∇V.",
        "The force points downhill in potential: F = −∇V.",
    ),
    Misconception(
        "work-integral-limits",
        "Integral evaluated at one end only",
        "Evaluates the antiderivative at the end point only, forgetting the lower limit.",
        "W = ∫₁² F·dr = [antiderivative]₁²: subtract its value at the starting point.",
    ),
    Misconception(
        "elastic-inelastic-confusion",
        "Elastic and inelastic collisions confused",
        "Uses the elastic-collision result for a perfectly inelastic collision or the reverse.",
        "In a perfectly inelastic collision the bodies move off together with v = Σmv / Σm.",
    ),
    Misconception(
        "tension-equals-weight",
        "Tension taken as a weight",
        "Sets the string tension equal to one of the weights, as if the masses were at rest.",
        "A string's tension equals a weight only if the body hanging on it is in equilibrium.",
    ),
    Misconception(
        "lever-arm-inverted",
        "Lever arms swapped",
        "Balances F₁ a₁ = F₂ a₂ with the lever arms swapped.",
        "Virtual work: F₁ δs₁ = F₂ δs₂ with δs proportional to each force's own lever arm.",
    ),
    Misconception(
        "one-mass-only",
        "Divided by one mass only",
        "Divides the total momentum by one body's mass instead of the combined mass.",
        "Divide by the total mass of everything that moves together, not by one mass.",
    ),
    Misconception(
        "whole-mass-used",
        "Whole mass instead of the fragment's",
        "Uses the original total mass M where the remaining fragment's mass M − m is needed.",
        "After the explosion the other fragment has mass M − m₁, not M.",
    ),
    Misconception(
        "total-momentum-for-velocity",
        "Total momentum given for a velocity",
        "Stops at P = Σmᵢvᵢ (or Σmᵢrᵢ) without dividing by the total mass M.",
        "The sum Σmᵢvᵢ (or Σmᵢxᵢ) still has to be divided by the total mass M.",
    ),
    Misconception(
        "mass-omitted",
        "Mass left out",
        "Computes r × v (or another product) without the mass factor.",
        "The mass is missing: p = m v.",
    ),
    Misconception(
        "dot-for-cross",
        "Dot product for a cross product",
        "Uses r · p or r · F (a scalar) where the vector product is required.",
        "Angular momentum and torque are vector (cross) products, not dot products.",
    ),
    Misconception(
        "component-confusion",
        "Wrong component",
        "Reports a different Cartesian component (x for y, y for z, …) or differentiates with respect to the wrong variable.",
        "This is a different component (or variable) from the one the question asks for.",
    ),
    Misconception(
        "constant-force-assumed",
        "Variable force treated as constant",
        "Multiplies the force at one end by the displacement instead of integrating.",
        "The quantity varies, so it must be integrated, not treated as constant.",
    ),
    Misconception(
        "power-rule-slip",
        "Power rule slip",
        "Integrates xⁿ as xⁿ⁺¹ without dividing by n + 1 (or forgets a similar factor).",
        "The power rule was misapplied: d/dx xⁿ = n xⁿ⁻¹ and ∫xⁿ dx = xⁿ⁺¹/(n + 1).",
    ),
    Misconception(
        "assumed-path-independent",
        "Path independence assumed",
        "Evaluates the work along a straight line although the force is not conservative.",
        "∇ × F ≠ 0 here, so the work depends on the path; integrate along the given path.",
    ),
    Misconception(
        "component-dropped",
        "A component of the force dropped",
        "Integrates only one component of F · dr.",
        "F · dr = Fₓ dx + F_y dy: both terms contribute.",
    ),
    Misconception(
        "speeds-added",
        "Speeds added instead of energies",
        "Adds the initial speed to the speed gained instead of adding kinetic energies.",
        "Energy adds, not speed: ½mv² = ½mv₀² + mgh.",
    ),
    Misconception(
        "curl-not-checked",
        "Conservative field chosen without testing the curl",
        "Picks a field that looks symmetric but whose mixed partial derivatives differ.",
        "Test ∇ × F = 0: for example ∂F_y/∂x must equal ∂Fₓ/∂y.",
    ),
    Misconception(
        "potential-for-force",
        "Potential given for the force",
        "Reports the value of V (or a gradient component) instead of the force component.",
        "The force is F = −∇V: differentiate, then evaluate.",
    ),
    Misconception(
        "plane-for-space",
        "Plane counted for space",
        "Counts 2 coordinates per particle (motion in a plane) although the particles move in space.",
        "In three dimensions each free particle has 3 coordinates.",
    ),
    Misconception(
        "space-for-plane",
        "Space counted for a plane",
        "Counts 3 coordinates per particle although the particles are confined to a plane.",
        "In a plane each free particle has 2 coordinates, not 3.",
    ),
    Misconception(
        "constraints-ignored",
        "Constraints ignored",
        "Counts the coordinates without subtracting the constraints.",
        "Each independent holonomic constraint removes one degree of freedom.",
    ),
    Misconception(
        "rheonomous-scleronomous-swap",
        "Time dependence misjudged",
        "Calls a constraint scleronomous although t appears explicitly (or the reverse).",
        "Rheonomous constraints contain the time t explicitly; scleronomous ones do not.",
    ),
    Misconception(
        "holonomy-misjudged",
        "Inequality or differential taken as holonomic",
        "Calls an inequality or a non-integrable differential relation holonomic (or the reverse).",
        "Holonomic constraints are equations f(r₁, r₂, …, t) = 0; inequalities and non-integrable differential relations are non-holonomic.",
    ),
    Misconception(
        "mass-for-weight",
        "Mass used as a force",
        "Uses the mass m (kg) where the weight mg (N) is needed.",
        "A mass in kilograms was used where a force (the weight m g, in newtons) is needed.",
    ),
    Misconception(
        "modulus-for-parameter",
        "Modulus k passed for the parameter m = k²",
        "Calls K(m) with the modulus k = sin(θ₀/2) instead of the parameter m = k².",
        "K(m) takes the parameter m = k² = sin²(θ₀/2), not the modulus k.",
    ),
    Misconception(
        "derivative-on-wrong-term",
        "Derivative on the wrong term",
        "Attaches the time derivative to the potential term instead of the kinetic one.",
        "Only the kinetic term carries the velocity (T) or acceleration (equation of motion).",
    ),
    Misconception(
        "extra-dot",
        "An extra time derivative",
        "Writes ẍ (or θ̈) where the velocity ẋ (θ̇) belongs, e.g. in the kinetic energy.",
        "The kinetic energy depends on the velocity ẋ, not on the acceleration ẍ.",
    ),
    Misconception(
        "missing-factor-2",
        "Missing factor 2",
        "Drops a factor 2 (e.g. T = m₁m₂g/(m₁ + m₂) instead of 2m₁m₂g/(m₁ + m₂)).",
        "A factor 2 is missing.",
    ),
    Misconception(
        "inertia-force-omitted",
        "Reversed effective force omitted",
        "Writes the virtual-work condition Σ F⁽ᵃ⁾·δr = 0 for a moving system, leaving out −ṗᵢ.",
        "D'Alembert's principle adds the reversed effective force: Σ (Fᵢ − ṗᵢ)·δrᵢ = 0.",
    ),
    Misconception(
        "principle-confusion",
        "Principles confused",
        "Gives another principle's equation (e.g. F = −∇V) for the one asked about.",
        "This is a different statement; compare what each principle asserts.",
    ),
    Misconception(
        "centrifugal-term-dropped",
        "Rheonomous constraint ignored",
        "Treats the bead on the rotating wire as free of radial force, so it stays where it started.",
        "The term ½mω²r² in T (from the moving constraint) drives the bead outwards: r̈ = ω²r.",
    ),
    Misconception(
        "near-miss",
        "Near miss (documented last resort)",
        "A value close to, but outside the tolerance of, the key; used only when the named "
        "errors cannot fill the option set. Values: the key times 1 ± 0.1, 0.15, 0.2, 0.3, 0.4, 0.5.",
        "Close, but not within the accepted tolerance; recheck the arithmetic.",
    ),
)

CATALOGUE: dict[str, Misconception] = {m.name: m for m in _ENTRIES}

#: Multipliers of the key tried, in order, by the near-miss fallback.
NEAR_MISS_FACTORS: tuple[float, ...] = (1.1, 0.9, 1.15, 0.85, 1.2, 0.8, 1.3, 0.7, 1.4, 0.6, 1.5)


def get(name: str) -> Misconception:
    """The catalogue entry ``name`` (a KeyError names the unknown misconception)."""
    try:
        return CATALOGUE[name]
    except KeyError:
        raise KeyError(f"unknown misconception {name!r}") from None


def feedback_for(name: str, **values: Any) -> str:
    return get(name).feedback(**values)
