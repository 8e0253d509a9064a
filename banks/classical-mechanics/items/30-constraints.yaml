# Constraints (holonomic, non-holonomic, scleronomous, rheonomous, with the seed's
# examples), degrees of freedom and generalised coordinates.
# Hand-authored for this bank (CC-BY-4.0).
schema: quizgen-items/1
items:
  # ---------------------------------------------------------------- classification
  - id: cm-con-01
    type: matching
    stem: Match each constrained system with the correct classification of its constraint.
    answer:
      pairs:
        - prompt: 'A rigid body, $(\vec{r}_i-\vec{r}_j)^2-c_{ij}^2=0$'
          match: holonomic and scleronomous
        - prompt: A bead on a circular wire hoop that is spun about a vertical diameter at a prescribed angular velocity
          match: holonomic and rheonomous
        - prompt: 'A particle placed on the outside of a sphere, $r^2-a^2\geq 0$'
          match: non-holonomic (an inequality)
        - prompt: A vertical disc rolling without slipping on a horizontal plane
          match: non-holonomic (non-integrable relations between differentials)
      distractors: [not a constraint at all]
    explanation: |-
      * Rigid body: an equation among coordinates with no explicit $t$: holonomic and
        scleronomous.
      * Spinning hoop: in fixed axes the wire's plane turns as $\phi=\omega t$, so the
        constraint equation contains $t$ explicitly: holonomic and rheonomous.
      * Particle on a sphere under gravity: the condition is the *inequality*
        $r^2-a^2\geq 0$; $r=a$ holds only while the particle
        stays on the sphere, and $r>a$ after it leaves: non-holonomic.
      * Rolling disc: $dx-a\sin\theta\,d\phi=0$ and $dy+a\cos\theta\,d\phi=0$ cannot be
        integrated without solving the motion: non-holonomic.
    topic: classical-mechanics/constraints/classification
    bloom: understand
    difficulty: 3
    tags: [holonomic, non-holonomic, rheonomous, scleronomous, seed-fix]

  - id: cm-con-02
    type: true_false
    stem: A holonomic constraint may depend explicitly on time.
    answer: {value: true}
    explanation: |-
      True. Holonomic means expressible as $f(\vec{r}_1,\vec{r}_2,\ldots,t)=0$, and $t$ is allowed
      in $f$. A pendulum whose string is pulled in at a given rate, $x^2+y^2=l(t)^2$, has a
      holonomic *rheonomous* constraint. The two classifications (holonomic or not;
      scleronomous or rheonomous) are independent.
    topic: classical-mechanics/constraints/classification
    bloom: understand
    difficulty: 2
    tags: [holonomic, rheonomous]

  - id: cm-con-03
    type: single_choice
    stem: A bead slides on a straight rigid wire that is made to rotate in a horizontal plane about one end at a constant, prescribed angular velocity $\omega$. The constraint on the bead is ____.
    options:
      - text: holonomic and rheonomous
        correct: true
      - text: holonomic and scleronomous
        misconception: ignores-moving-constraint
      - text: non-holonomic and scleronomous
      - text: non-holonomic and rheonomous
    explanation: |-
      In plane polar coordinates the bead must satisfy $\theta-\omega t=0$ (and $z=0$): an
      equation among coordinates, hence **holonomic**, but containing $t$ explicitly, hence
      **rheonomous**, like the chapter's "wire moving in some prescribed fashion". The bead
      keeps one degree of freedom, $r$.
    topic: classical-mechanics/constraints/classification
    bloom: apply
    difficulty: 2
    tags: [rheonomous, holonomic, bead-on-wire]

  - id: cm-con-04
    type: multiple_choice
    stem: Which of these constraints, taken from the chapter's examples, are holonomic? Select all that apply.
    options:
      - text: 'A simple pendulum in a vertical plane, $x^2+y^2=l^2$'
        correct: true
        fraction: 34
      - text: 'A particle on an inclined plane of angle $\alpha$, $y-x\tan\alpha=0$'
        correct: true
        fraction: 33
      - text: 'A particle on a circular rim in the $yz$-plane, $x=0$ and $y^2+z^2=a^2$'
        correct: true
        fraction: 33
      - text: 'A particle placed on the outside of a sphere, $r^2-a^2\geq 0$'
        fraction: -50
      - text: 'A vertical disc rolling without slipping, $dx-a\sin\theta\,d\phi=0$'
        fraction: -50
    explanation: |-
      The first three are equations among the coordinates, so they are holonomic (for the
      incline, $x$ horizontal and $y$ vertical measured from the foot of the plane). The
      sphere condition is an inequality and the rolling
      condition is a non-integrable relation between differentials: both are non-holonomic.
    topic: classical-mechanics/constraints/classification
    bloom: analyze
    difficulty: 3
    tags: [holonomic, non-holonomic, seed-fix]

  - id: cm-con-05
    type: short_answer
    stem: What name is given to a constraint whose equation contains the time explicitly? (one word)
    answer:
      accepted: [rheonomous, rheonomic, rheonomous constraint, rheonomic constraint]
      case_sensitive: false
    explanation: |-
      **Rheonomous** (also *rheonomic*). A constraint with no explicit time dependence is
      *scleronomous*. Example: a bead on a wire fixed in space is scleronomous; if the wire
      is moved in a prescribed way the constraint becomes rheonomous.
    topic: classical-mechanics/constraints/classification
    bloom: remember
    difficulty: 1
    tags: [rheonomous]

  # ---------------------------------------------------------------- degrees of freedom
  - id: cm-dof-01
    type: single_choice
    stem: How many degrees of freedom does a free rigid body (not all of whose particles lie on one line) have in space?
    options:
      - text: '6'
        correct: true
      - text: '3'
      - text: '5'
      - text: '9'
    explanation: |-
      Three coordinates fix the position of one point of the body (e.g. the centre of mass)
      and three angles (e.g. Euler angles) fix its orientation: $3+3=6$. Equivalently, three
      non-collinear points have $9$ coordinates, and the three rigid-body constraints
      $(\vec{r}_i-\vec{r}_j)^2-c_{ij}^2=0$ remove $3$, leaving $6$.
    topic: classical-mechanics/constraints/degrees-of-freedom
    bloom: understand
    difficulty: 2
    tags: [rigid-body, degrees-of-freedom]

  - id: cm-dof-02
    type: short_answer
    stem: A diatomic molecule is modelled as two point masses joined by a rigid massless rod and moves freely in space. How many degrees of freedom does it have? (a whole number)
    answer:
      accepted: ['5', five]
      case_sensitive: false
    explanation: |-
      Two free particles need $3\times 2=6$ coordinates; one holonomic constraint,
      $|\vec{r}_1-\vec{r}_2|=d$, removes one: $6-1=5$ (three for the centre of mass and two
      angles for the direction of the rod). In general $N$ particles with $k$ independent
      holonomic constraints have $3N-k$ degrees of freedom.
    topic: classical-mechanics/constraints/degrees-of-freedom
    bloom: apply
    difficulty: 2
    tags: [degrees-of-freedom, 3N-k]

  - id: cm-dof-03
    type: single_choice
    stem: A double pendulum (two bobs, two light rigid rods) swings in a fixed vertical plane. How many generalised coordinates are needed, and which is a natural choice?
    options:
      - text: two, the angles $\theta_1$ and $\theta_2$ of the rods from the vertical
        correct: true
      - text: four, the Cartesian coordinates $(x_1, y_1, x_2, y_2)$ of the bobs
      - text: one, the angle $\theta_1$ of the upper rod
      - text: six, the coordinates of the two bobs in space
    explanation: |-
      Two bobs in a plane have $2\times 2=4$ coordinates, and the two rod lengths give two
      holonomic constraints, $x_1^2+y_1^2=l_1^2$ and $(x_2-x_1)^2+(y_2-y_1)^2=l_2^2$:
      $4-2=2$ degrees of freedom. The angles $\theta_1$, $\theta_2$ satisfy the constraints
      automatically, which is why they are good generalised coordinates.
    topic: classical-mechanics/constraints/degrees-of-freedom
    bloom: apply
    difficulty: 2
    tags: [double-pendulum, generalised-coordinates]

  - id: cm-dof-04
    type: true_false
    stem: Generalised coordinates must have the dimension of length.
    answer: {value: false}
    explanation: |-
      False. Any set of independent quantities that fixes the configuration will do: angles
      ($\theta$ for the pendulum), lengths ($x$ for Atwood's machine), or even areas or
      amplitudes. The generalised force $Q_j=\sum_i\vec{F}_i\cdot\partial\vec{r}_i/\partial q_j$
      then has whatever dimension makes $Q_j\,\delta q_j$ a work, e.g. a torque (N m) for an
      angle.
    topic: classical-mechanics/constraints/degrees-of-freedom
    bloom: understand
    difficulty: 1
    tags: [generalised-coordinates]

  - id: cm-dof-05
    type: matching
    stem: Match each system with its number of degrees of freedom.
    answer:
      pairs:
        - prompt: a free particle in space
          match: '3'
        - prompt: a particle constrained to the surface of a sphere
          match: '2'
        - prompt: a simple pendulum swinging in a vertical plane
          match: '1'
        - prompt: two free particles in space
          match: '6'
      distractors: ['4']
    explanation: |-
      Free particle: $(x, y, z)$, 3. On a sphere $x^2+y^2+z^2=a^2$ removes one: $(\theta,\phi)$,
      2. A plane pendulum: two plane coordinates minus $x^2+y^2=l^2$: only $\theta$, 1. Two free
      particles: $3\times 2=6$.
    topic: classical-mechanics/constraints/degrees-of-freedom
    bloom: apply
    difficulty: 1
    tags: [degrees-of-freedom, seed-fix]
