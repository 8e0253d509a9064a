# Mechanics of a system of particles: centre of mass and the conservation laws for
# systems (momentum, angular momentum, energy with internal potentials).
# Hand-authored for this bank (CC-BY-4.0).
schema: quizgen-items/1
items:
  # ---------------------------------------------------------------- centre of mass
  - id: cm-com-01
    type: numeric
    stem: |-
      Three particles lie on the $x$-axis: $2.0\ \mathrm{kg}$ at $x=0$, $3.0\ \mathrm{kg}$ at
      $x=1.0\ \mathrm{m}$ and $5.0\ \mathrm{kg}$ at $x=4.0\ \mathrm{m}$. Where is their centre
      of mass?
    answer: {value: 2.3, tolerance_abs: 0.02, unit: m, sig_figs: 2}
    explanation: |-
      $$X=\frac{\sum_i m_i x_i}{\sum_i m_i}=\frac{2.0\times 0+3.0\times 1.0+5.0\times 4.0}{2.0+3.0+5.0}=\frac{23}{10}=2.3\ \mathrm{m}.$$
    topic: classical-mechanics/system/centre-of-mass
    bloom: apply
    difficulty: 1
    tags: [centre-of-mass]

  - id: cm-com-02
    type: numeric
    stem: |-
      Particles of mass $1.0\ \mathrm{kg}$, $1.0\ \mathrm{kg}$ and $2.0\ \mathrm{kg}$ are at the
      points $(0, 0)$, $(2.0, 0)$ and $(0, 2.0)$ (coordinates in metres). How far is their
      centre of mass from the origin?
    answer: {value: 1.118, tolerance_rel: 0.01, unit: m, sig_figs: 3}
    explanation: |-
      $\vec{R}=\sum_i m_i\vec{r}_i/M$ with $M=4.0\ \mathrm{kg}$:
      $X=(1.0\times 0+1.0\times 2.0+2.0\times 0)/4.0=0.50\ \mathrm{m}$,
      $Y=(1.0\times 0+1.0\times 0+2.0\times 2.0)/4.0=1.0\ \mathrm{m}$, so
      $$|\vec{R}|=\sqrt{0.50^2+1.0^2}=1.12\ \mathrm{m}.$$
    topic: classical-mechanics/system/centre-of-mass
    bloom: apply
    difficulty: 2
    tags: [centre-of-mass, two-dimensions]

  - id: cm-com-03
    type: single_choice
    stem: A shell fired from a gun explodes in mid-air into several fragments. Neglecting air resistance, the centre of mass of the fragments, until the first fragment lands, ____.
    options:
      - text: continues along the parabola the shell would have followed
        correct: true
      - text: stops and falls vertically
      - text: moves in a straight line at constant velocity
      - text: moves along a path that depends on the sizes of the fragments
    explanation: |-
      Summing Newton's law over all particles, the internal forces cancel in pairs
      ($\vec{F}_{ij}+\vec{F}_{ji}=0$), leaving
      $$M\ddot{\vec{R}}=\sum_i \vec{F}_i^{(e)}=M\vec{g}.$$
      The explosion forces are internal, so the centre of mass keeps the acceleration
      $\vec{g}$ and the same initial velocity: it follows the original parabola.
    topic: classical-mechanics/system/centre-of-mass
    bloom: understand
    difficulty: 2
    tags: [centre-of-mass, internal-forces, projectile]

  - id: cm-com-04
    type: true_false
    stem: The centre of mass of a system of particles must coincide with the position of one of the particles.
    answer: {value: false}
    explanation: |-
      False. $\vec{R}=\sum_i m_i\vec{r}_i/M$ is a weighted average of the positions; it can lie
      where there is no particle, e.g. midway between two equal masses, or at the centre of a
      ring.
    topic: classical-mechanics/system/centre-of-mass
    bloom: understand
    difficulty: 1
    tags: [centre-of-mass]

  - id: cm-com-05
    type: single_choice
    stem: |-
      When $\vec{F}_i=m_i\ddot{\vec{r}}_i$ with $\vec{F}_i=\vec{F}_i^{(e)}+\sum_{j\neq i}\vec{F}_{ij}$ is
      summed over all particles, the result is $M\ddot{\vec{R}}=\sum_i \vec{F}_i^{(e)}$. Why do
      the internal forces drop out?
    options:
      - text: 'By the third law $\vec{F}_{ij}+\vec{F}_{ji}=0$, so $\sum_i\sum_{j\neq i}\vec{F}_{ij}=0$.'
        correct: true
      - text: Each internal force $\vec{F}_{ij}$ is zero.
        misconception: internal-forces-vanish-individually
      - text: Internal forces are always much smaller than external forces.
      - text: The internal forces are perpendicular to the velocities.
    explanation: |-
      The correct sum is
      $$\sum_i \vec{F}_i=\frac{d^2}{dt^2}\sum_i m_i\vec{r}_i=\sum_i\vec{F}_i^{(e)}+\sum_i\sum_{j\neq i}\vec{F}_{ij}.$$
      In the double sum every pair appears twice, as $\vec{F}_{ij}+\vec{F}_{ji}$,
      and each such pair sum is zero by Newton's third law. The internal forces themselves are
      not zero; only their total is.
    topic: classical-mechanics/system/centre-of-mass
    bloom: understand
    difficulty: 2
    tags: [internal-forces, third-law, seed-fix]

  # ---------------------------------------------------------------- conservation laws for systems
  - id: cm-sys-01
    type: numeric
    stem: |-
      Two skaters, of mass $62\ \mathrm{kg}$ and $45\ \mathrm{kg}$, stand at rest on smooth ice
      and push each other apart. The heavier skater moves off at $1.8\ \mathrm{m/s}$. With what
      speed does the lighter skater move off?
    answer: {value: 2.48, tolerance_rel: 0.01, unit: m/s, sig_figs: 3}
    explanation: |-
      The pushes are internal forces and the net external horizontal force is zero, so the
      total momentum stays zero: $\vec{P}=M\vec{V}=m_1\vec{v}_1+m_2\vec{v}_2=0$ (the centre of
      mass stays at rest). Hence
      $$v_2=\frac{m_1v_1}{m_2}=\frac{62\times 1.8}{45}=2.48\ \mathrm{m/s},$$
      in the opposite direction.
    topic: classical-mechanics/system/conservation-laws
    bloom: apply
    difficulty: 1
    tags: [momentum-conservation, recoil]

  - id: cm-sys-02
    type: multiple_choice
    stem: |-
      The internal forces of a system are equal and opposite and act along the lines joining
      the particles. Which quantities can the internal forces **not** change? Select all that
      apply.
    options:
      - text: the total linear momentum of the system
        correct: true
        fraction: 50
      - text: the total angular momentum of the system about a fixed point
        correct: true
        fraction: 50
      - text: the total kinetic energy of the system
        fraction: -50
      - text: the velocity of each individual particle
        fraction: -50
    explanation: |-
      $d\vec{P}/dt=\sum_i\vec{F}_i^{(e)}$ because the internal forces cancel in pairs, and
      $$\frac{d\vec{L}}{dt}=\sum_i\vec{r}_i\times\vec{F}_i^{(e)}+\sum_i\sum_{j\neq i}\vec{r}_i\times\vec{F}_{ij},$$
      where the pair $(\vec{r}_i-\vec{r}_j)\times\vec{F}_{ij}$ vanishes when $\vec{F}_{ij}$ lies
      along $\vec{r}_i-\vec{r}_j$. Internal forces **can** do work
      and change the kinetic energy (an explosion, a compressed spring), and they obviously
      change individual velocities.
    topic: classical-mechanics/system/conservation-laws
    bloom: analyze
    difficulty: 3
    tags: [internal-forces, angular-momentum, momentum-conservation, seed-fix]

  - id: cm-sys-03
    type: numeric
    stem: |-
      Three particles, each of mass $2.0\ \mathrm{kg}$, sit at the corners of an equilateral
      triangle of side $0.50\ \mathrm{m}$. Using the pair potential
      $V_{ij}=-G m_i m_j/r_{ij}$ with $G=6.674\times 10^{-11}\ \mathrm{N\,m^2/kg^2}$, what is the
      total internal potential energy $\frac{1}{2}\sum_i\sum_{j\neq i}V_{ij}$ of the system?
    answer: {value: -1.602e-9, tolerance_rel: 0.01, unit: J, sig_figs: 4}
    explanation: |-
      The double sum $\sum_i\sum_{j\neq i}$ contains $3\times 2=6$ terms, each pair twice, so
      the factor $\frac{1}{2}$ leaves the 3 distinct pairs:
      $$V=3\times\left(-\frac{Gm^2}{a}\right)=-\frac{3\times 6.674\times 10^{-11}\times 2.0^2}{0.50}=-1.60\times 10^{-9}\ \mathrm{J}.$$
      Without the $\frac{1}{2}$ one would get twice this value.
    topic: classical-mechanics/system/conservation-laws
    bloom: apply
    difficulty: 3
    tags: [internal-potential, pair-counting, seed-fix]

  - id: cm-sys-04
    type: true_false
    stem: Internal forces cannot change the total kinetic energy of a system of particles.
    answer: {value: false}
    explanation: |-
      False. The total work is $W_{12}=\sum_i\int_1^2\vec{F}_i^{(e)}\cdot d\vec{r}_i+\sum_i\sum_{j\neq i}\int_1^2\vec{F}_{ij}\cdot d\vec{r}_i=T_2-T_1$.
      The internal term pairs into $\vec{F}_{ij}\cdot(d\vec{r}_i-d\vec{r}_j)$, which is not zero
      when the distance between the particles changes. In an explosion the internal forces
      create kinetic energy from chemical energy; only for a rigid body ($r_{ij}$ constant) do
      the internal forces do no work.
    topic: classical-mechanics/system/conservation-laws
    bloom: understand
    difficulty: 2
    tags: [internal-forces, kinetic-energy]

  - id: cm-sys-05
    type: short_answer
    stem: |-
      The total potential energy of a system with conservative external and central internal
      forces is $V=\sum_i V_i+c\sum_i\sum_{j\neq i}V_{ij}$. What is the numerical factor $c$?
    answer:
      accepted: ['1/2', '0.5', half, one half, one-half]
      case_sensitive: false
    explanation: |-
      $c=\frac{1}{2}$: in the double sum each pair $(i,j)$ appears twice, as $V_{ij}$ and
      $V_{ji}=V_{ij}$, so
      $W_{12}=-\left[\sum_i V_i+\frac{1}{2}\sum_i\sum_{j\neq i}V_{ij}\right]_1^2=V_1-V_2$.
    topic: classical-mechanics/system/conservation-laws
    bloom: remember
    difficulty: 2
    tags: [internal-potential, pair-counting, seed-fix]

  - id: cm-sys-06
    type: single_choice
    stem: The total internal torque $\sum_i\sum_{j\neq i}\vec{r}_i\times\vec{F}_{ij}$ on a system of particles vanishes if the internal forces ____.
    options:
      - text: are equal and opposite and directed along the lines joining the particles
        correct: true
      - text: are equal and opposite, whatever their direction
        misconception: weak-law-suffices-for-torque
      - text: are conservative
      - text: are much smaller than the external forces
    explanation: |-
      Grouping the terms in pairs, $\vec{r}_i\times\vec{F}_{ij}+\vec{r}_j\times\vec{F}_{ji}=(\vec{r}_i-\vec{r}_j)\times\vec{F}_{ij}$
      using $\vec{F}_{ji}=-\vec{F}_{ij}$. This is zero only if $\vec{F}_{ij}$ is parallel to
      $\vec{r}_i-\vec{r}_j$ (the *strong* law of action and reaction, e.g. central forces such
      as $\vec{F}_{ij}=-(\vec{r}_i-\vec{r}_j)\frac{1}{r_{ij}}\frac{\partial V_{ij}}{\partial r_{ij}}$).
      Equal and opposite forces that are not collinear form a couple with non-zero torque.
    topic: classical-mechanics/system/conservation-laws
    bloom: understand
    difficulty: 3
    tags: [internal-torque, strong-law, seed-fix]

  - id: cm-sys-07
    type: single_choice
    stem: For the distance $r_{ij}=\left[(x_i-x_j)^2+(y_i-y_j)^2+(z_i-z_j)^2\right]^{1/2}$ between particles $i$ and $j$, the partial derivative $\partial r_{ij}/\partial x_i$ is ____.
    options:
      - text: '$\frac{x_i-x_j}{r_{ij}}$'
        correct: true
      - text: '$\frac{x_i-x_j}{x_{ij}}$'
        misconception: seed-denominator-misprint
      - text: '$2(x_i-x_j)$'
      - text: '$\frac{x_j-x_i}{r_{ij}}$'
    explanation: |-
      $\frac{\partial r_{ij}}{\partial x_i}=\frac{1}{2}\left[\ldots\right]^{-1/2}\cdot 2(x_i-x_j)=\frac{x_i-x_j}{r_{ij}}$.
      With the chain rule this gives the central internal force
      $$\vec{F}_{ij}=-\nabla_i V_{ij}=-\frac{\vec{r}_i-\vec{r}_j}{r_{ij}}\frac{\partial V_{ij}}{\partial r_{ij}},\quad \vec{F}_{ji}=-\nabla_j V_{ij}=-\vec{F}_{ij}.$$
    topic: classical-mechanics/system/conservation-laws
    bloom: apply
    difficulty: 2
    tags: [central-force, chain-rule, seed-fix]
