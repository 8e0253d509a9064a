# The 21 multiple-choice questions printed at the end of the seed chapter
# (source/000_177a6ea2e813786c.txt, lines 966-1115), in document order, with the
# seed's options (in the seed's order) and the seed's keys ("Ans:" lines).
# Wording cleaned of OCR damage only; explanations drawn from the chapter with its
# physics corrected -- every correction is listed in ../NOTES.md.
schema: quizgen-items/1
items:
  - id: cm-seed-01
    type: single_choice
    stem: The number of independent variables (coordinates) needed for a free particle in space is ____.
    options:
      - text: one
      - text: two
      - text: three
        correct: true
      - text: zero
    explanation: |-
      A free particle in space needs three independent coordinates, e.g. $(x, y, z)$ or
      $(r, \theta, \phi)$, so it has **three degrees of freedom**. Each independent holonomic
      constraint removes one: a particle confined to the surface of a sphere, $x^2+y^2+z^2=a^2$,
      needs only two ($\theta$, $\phi$), and a simple pendulum swinging in a vertical plane,
      $x^2+y^2=l^2$, needs only one ($\theta$).
    topic: classical-mechanics/constraints/degrees-of-freedom
    bloom: remember
    difficulty: 1
    tags: [seed, degrees-of-freedom, free-particle]
    source: {document: source/000_177a6ea2e813786c.txt, label: "1", position: 1, line: 968}

  - id: cm-seed-02
    type: single_choice
    stem: ____ constraints are independent of time.
    options:
      - text: Holonomic
      - text: Non-holonomic
      - text: Scleronomous
        correct: true
      - text: Rheonomous
    explanation: |-
      Constraints whose equations do **not** contain the time explicitly are *scleronomous*;
      those that do are *rheonomous*. Example from the chapter: a bead sliding on a rigid
      curved wire fixed in space is under a scleronomous constraint; if the wire is moved
      in a prescribed way the constraint becomes rheonomous. "Holonomic" and
      "non-holonomic" are a different classification (whether the constraint can be written
      as an equation $f(\vec{r}_1, \vec{r}_2, \ldots, t)=0$), and a holonomic constraint may
      or may not depend on time.
    topic: classical-mechanics/constraints/classification
    bloom: remember
    difficulty: 1
    tags: [seed, scleronomous, constraints]
    source: {document: source/000_177a6ea2e813786c.txt, label: "2", position: 2, line: 975}

  - id: cm-seed-03
    type: single_choice
    stem: ____ constraints are time dependent.
    options:
      - text: Holonomic
      - text: Non-holonomic
      - text: Scleronomous
      - text: Rheonomous
        correct: true
    explanation: |-
      A constraint whose equation contains the time $t$ explicitly is *rheonomous*, e.g. a
      bead on a wire that is moved in a prescribed fashion, or a pendulum whose string is
      shortened at a given rate, $x^2+y^2=l(t)^2$. A constraint with no explicit $t$ is
      *scleronomous*. Holonomic/non-holonomic is a separate classification.
    topic: classical-mechanics/constraints/classification
    bloom: remember
    difficulty: 1
    tags: [seed, rheonomous, constraints]
    source: {document: source/000_177a6ea2e813786c.txt, label: "3", position: 3, line: 982}

  - id: cm-seed-04
    type: single_choice
    stem: The Lagrangian equations of motion are ____ order differential equations.
    options:
      - text: first
      - text: second
        correct: true
      - text: zero
      - text: fourth
    explanation: |-
      Lagrange's equation
      $$\frac{d}{dt}\left(\frac{\partial L}{\partial \dot{q}_j}\right)-\frac{\partial L}{\partial q_j}=0$$
      takes the time derivative of $\partial L/\partial \dot{q}_j$, which already contains
      $\dot{q}_j$; the result contains $\ddot{q}_j$. For $n$ generalised coordinates one gets
      $n$ **second-order** equations, e.g. $\ddot{\theta}+\frac{g}{l}\sin\theta=0$ for the
      simple pendulum and $m\ddot{x}+kx=0$ for the harmonic oscillator.
    topic: classical-mechanics/lagrange/equations
    bloom: remember
    difficulty: 1
    tags: [seed, lagrange-equations, order]
    source: {document: source/000_177a6ea2e813786c.txt, label: "4", position: 4, line: 989}

  - id: cm-seed-05
    type: single_choice
    stem: If the total external force acting on the body is zero, which of the following physical quantities is conserved?
    options:
      - text: force
      - text: linear momentum
        correct: true
      - text: angular momentum
      - text: energy
    explanation: |-
      For a system of particles the internal forces cancel in pairs ($\vec{F}_{ij}+\vec{F}_{ji}=0$),
      so summing Newton's second law over all particles gives
      $$\sum_i \vec{F}_i^{(e)}=\frac{d\vec{P}}{dt}=M\ddot{\vec{R}},\quad \vec{P}=\sum_i m_i\vec{v}_i=M\vec{V},$$
      where $\vec{V}=d\vec{R}/dt$ is the velocity of the centre of mass. If the total
      external force is zero, $d\vec{P}/dt=0$: the **total linear momentum is conserved**.
      (Angular momentum needs zero external *torque*; energy needs conservative forces.)
    topic: classical-mechanics/particle/linear-momentum
    bloom: remember
    difficulty: 1
    tags: [seed, linear-momentum, conservation]
    source: {document: source/000_177a6ea2e813786c.txt, label: "5", position: 5, line: 996}

  - id: cm-seed-06
    type: single_choice
    stem: If the external torque acting on the body is zero, which of the following physical quantities is conserved?
    options:
      - text: force
      - text: linear momentum
      - text: angular momentum
        correct: true
      - text: energy
    explanation: |-
      With $\vec{L}=\vec{r}\times\vec{p}$,
      $$\frac{d\vec{L}}{dt}=\dot{\vec{r}}\times m\dot{\vec{r}}+\vec{r}\times\frac{d\vec{p}}{dt}=\vec{r}\times\vec{F}=\vec{\tau},$$
      because $\vec{v}\times m\vec{v}=0$. The torque is $\vec{\tau}=\vec{r}\times\vec{F}$.
      If $\vec{\tau}=0$ then $d\vec{L}/dt=0$ and the **angular momentum is conserved**. For a system the internal torques cancel
      when the internal forces act along the lines joining the particles, so only the
      external torque matters.
    topic: classical-mechanics/particle/angular-momentum
    bloom: remember
    difficulty: 1
    tags: [seed, angular-momentum, torque, conservation]
    source: {document: source/000_177a6ea2e813786c.txt, label: "6", position: 6, line: 1003}

  - id: cm-seed-07
    type: single_choice
    stem: If the work done by the force in moving a particle from point 1 to point 2 is the same for any possible path between the points, then the force is ____.
    options:
      - text: conservative
        correct: true
      - text: non-conservative
      - text: Both (a) and (b)
        fixed_position: true
      - text: none of these
        fixed_position: true
    explanation: |-
      This is the definition used in the chapter: a force is **conservative** if the work
      done *on* the particle, $W_{12}=\int_1^2 \vec{F}\cdot d\vec{r}$, depends only on the end
      points and not on the path. Equivalently the work round any closed path is zero,
      $\oint \vec{F}\cdot d\vec{r}=0$, and the force can be written as $\vec{F}=-\nabla V$.
      Friction is the standard counter-example: its work depends on the length of the path.
    topic: classical-mechanics/particle/conservative-forces
    bloom: remember
    difficulty: 1
    tags: [seed, conservative-force, path-independence]
    source: {document: source/000_177a6ea2e813786c.txt, label: "7", position: 7, line: 1010}

  - id: cm-seed-08
    type: single_choice
    stem: If the forces $\vec{F}$ are derivable from a scalar potential energy function $V$, then the relation between force and potential energy is ____.
    options:
      - text: '$\vec{F}=-\nabla V$'
        correct: true
      - text: '$\vec{F}=\nabla V$'
      - text: '$V=-\nabla \vec{F}$'
      - text: '$V=\nabla \vec{F}$'
    explanation: |-
      $\vec{F}=-\nabla V$: the force points in the direction in which the potential energy
      *decreases* fastest. Then
      $$W_{12}=\int_1^2 \vec{F}\cdot d\vec{r}=-\int_1^2 \nabla V\cdot d\vec{r}=-\int_1^2 dV=V_1-V_2,$$
      since $\nabla V\cdot d\vec{r}=dV$ is the total differential of $V$. The work done by
      the force equals the *decrease* of potential energy. The gradient acts on a scalar, so
      "$\nabla\vec{F}$" in options {{opt:3}} and {{opt:4}} is not even a scalar.
    topic: classical-mechanics/particle/conservative-forces
    bloom: remember
    difficulty: 1
    tags: [seed, potential-energy, gradient]
    source: {document: source/000_177a6ea2e813786c.txt, label: "8", position: 8, line: 1017}

  - id: cm-seed-09
    type: single_choice
    stem: Which of the following statements about constraints is correct?
    options:
      - text: It is the restriction of the motion of a system of particles along a specified path.
      - text: It reduces the number of coordinates needed to specify the configuration of a system.
      - text: The condition imposed by it can be written mathematically as a relation satisfied by the coordinates of the particle at any time.
      - text: All of these
        correct: true
        fixed_position: true
    explanation: |-
      All three statements paraphrase the chapter: constraints are restrictions on the
      motion; they reduce the number of coordinates needed (a bead on a wire needs one
      coordinate instead of three); and the condition they impose can be written as a
      relation among the coordinates, e.g. $x^2+y^2=l^2$ for a simple pendulum. (Strictly
      the last statement describes *holonomic* constraints; non-holonomic ones appear as
      inequalities or non-integrable relations among differentials.)
    topic: classical-mechanics/constraints/classification
    bloom: understand
    difficulty: 2
    tags: [seed, constraints, definition, debatable-key]
    source: {document: source/000_177a6ea2e813786c.txt, label: "(9)", position: 9, line: 1024}

  - id: cm-seed-10
    type: single_choice
    stem: The constraints which cannot be expressed in the form of equations are ____.
    options:
      - text: Holonomic
      - text: Non-holonomic
        correct: true
      - text: generalised
      - text: conservative
    explanation: |-
      **Non-holonomic** constraints cannot be written as equations $f(\vec{r}_1,\vec{r}_2,\ldots,t)=0$
      connecting the coordinates and time. Examples from the chapter: a particle placed on
      the outside of a sphere obeys the *inequality* $r^2-a^2\geq 0$, with $r=a$ only while
      it stays on the sphere; and a vertical disc rolling
      without slipping obeys $dx-a\sin\theta\,d\phi=0$, $dy+a\cos\theta\,d\phi=0$, relations
      between differentials that cannot be integrated into equations among the coordinates.
    topic: classical-mechanics/constraints/classification
    bloom: remember
    difficulty: 1
    tags: [seed, non-holonomic, constraints]
    source: {document: source/000_177a6ea2e813786c.txt, label: "(10)", position: 10, line: 1032}

  - id: cm-seed-11
    type: single_choice
    stem: The constraints which can be expressed in the form of equations are ____.
    options:
      - text: Holonomic
        correct: true
      - text: Non-holonomic
      - text: generalised
      - text: conservative
    explanation: |-
      **Holonomic** constraints can be written as equations connecting the coordinates (and
      possibly time), $f(\vec{r}_1,\vec{r}_2,\ldots,t)=0$. Examples from the chapter: a rigid
      body, $(\vec{r}_i-\vec{r}_j)^2-c_{ij}^2=0$; a particle on an inclined plane,
      $y-x\tan\theta=0$; a particle on a circular rim in the $yz$-plane, $x=0$ and $y^2+z^2=a^2$.
      Each such equation can be used to eliminate one dependent coordinate.
    topic: classical-mechanics/constraints/classification
    bloom: remember
    difficulty: 1
    tags: [seed, holonomic, constraints]
    source: {document: source/000_177a6ea2e813786c.txt, label: "(11)", position: 11, line: 1039}

  - id: cm-seed-12
    type: single_choice
    stem: The equation of the principle of virtual work is ____.
    options:
      - text: '$\sum_i F_i^{(a)}\cdot\delta r_i=0$'
        correct: true
      - text: '$\sum_i (F_i-\dot{p}_i)\cdot\delta r_i=0$'
      - text: '$F=-\nabla V$'
      - text: '$\sum_i (F_i+\dot{p}_i)\cdot\delta r_i=0$'
    explanation: |-
      In equilibrium the total force on every particle vanishes, so the total virtual work
      $\delta W=\sum_i \vec{F}_i\cdot\delta\vec{r}_i=0$. Splitting $\vec{F}_i=\vec{F}_i^{(a)}+\vec{f}_i$
      (applied force plus force of constraint) and restricting to constraints whose forces do
      no virtual work (e.g. a smooth surface: $\vec{f}_i$ normal, $\delta\vec{r}_i$ tangent) gives
      the **principle of virtual work**
      $$\sum_i \vec{F}_i^{(a)}\cdot\delta\vec{r}_i=0.$$
      Option {{opt:2}} is D'Alembert's principle (the dynamic generalisation); {{opt:4}} has the wrong
      sign of the reversed effective force.
    topic: classical-mechanics/virtual-work
    bloom: remember
    difficulty: 2
    tags: [seed, virtual-work, equilibrium]
    source: {document: source/000_177a6ea2e813786c.txt, label: "(12)", position: 12, line: 1046}

  - id: cm-seed-13
    type: single_choice
    stem: The equation of D'Alembert's principle is ____.
    options:
      - text: '$\sum_i F_i^{(a)}\cdot\delta r_i=0$'
      - text: '$\sum_i (F_i-\dot{p}_i)\cdot\delta r_i=0$'
        correct: true
      - text: '$F=-\nabla V$'
      - text: '$\sum_i (F_i+\dot{p}_i)\cdot\delta r_i=0$'
    explanation: |-
      D'Alembert treats $-\dot{\vec{p}}_i$ as a *reversed effective force*: Newton's law
      $\vec{F}_i=\dot{\vec{p}}_i$ becomes the equilibrium condition $\vec{F}_i+(-\dot{\vec{p}}_i)=0$.
      Applying the principle of virtual work to this "equilibrium" and dropping the forces of
      constraint (which do no virtual work) gives
      $$\sum_i \left(\vec{F}_i^{(a)}-\dot{\vec{p}}_i\right)\cdot\delta\vec{r}_i=0,$$
      where $\vec{F}_i$ now means the *applied* force.
    topic: classical-mechanics/dalembert
    bloom: remember
    difficulty: 2
    tags: [seed, dalembert, virtual-work]
    source: {document: source/000_177a6ea2e813786c.txt, label: "(13)", position: 13, line: 1053}

  - id: cm-seed-14
    type: single_choice
    stem: >-
      When a force is not derivable from an ordinary potential $V(q_j)$ (the chapter's
      "Case II"), Lagrange's equations keep the form with $L=T-U$, where the generalised
      potential $U$ depends on the coordinates $q_j$ and also on the generalised ____.
    options:
      - text: position
      - text: force
      - text: momentum
      - text: velocity
        correct: true
    explanation: |-
      A **generalised potential** $U(q_j,\dot{q}_j)$ depends on the coordinates and on the
      generalised velocities $\dot{q}_j$; the generalised forces follow from
      $$Q_j=-\frac{\partial U}{\partial q_j}+\frac{d}{dt}\left(\frac{\partial U}{\partial \dot{q}_j}\right),$$
      and Lagrange's equations hold with $L=T-U$. The standard example is a charge in a
      magnetic field, $U=q\phi-q\vec{A}\cdot\vec{v}$. The position is already among the
      coordinates; the generalised force $Q_j$ is what $U$ yields, not one of its arguments;
      and the momentum is not a variable of $L(q_j,\dot{q}_j,t)$.

      A velocity-dependent potential does not by itself make a system non-conservative: the
      magnetic force $q\vec{v}\times\vec{B}$ is perpendicular to $\vec{v}$ and does no work.
    topic: classical-mechanics/lagrange/equations
    bloom: understand
    difficulty: 3
    tags: [seed, generalised-potential, velocity-dependent-potential, reworded-seed]
    source: {document: source/000_177a6ea2e813786c.txt, label: "(13)", position: 14, line: 1060}

  - id: cm-seed-15
    type: single_choice
    stem: The general form of Lagrange's equation of motion is ____.
    options:
      - text: '$\left[\frac{d}{dt}\left(\frac{\partial T}{\partial q_j}\right)-\frac{\partial T}{\partial q_j}\right]=Q_j$'
      - text: '$\left[\frac{d}{dt}\left(\frac{\partial T}{\partial \dot{q}_j}\right)+\frac{\partial T}{\partial q_j}\right]=Q_j$'
      - text: '$\left[\frac{d}{dt}\left(\frac{\partial T}{\partial \dot{q}_j}\right)-\frac{\partial T}{\partial q_j}\right]=Q_j$'
        correct: true
      - text: '$\left[\left(\frac{\partial T}{\partial q_j}\right)-\frac{d}{dt}\left(\frac{\partial T}{\partial q_j}\right)\right]=Q_j$'
    explanation: |-
      Starting from D'Alembert's principle with $\delta\vec{r}_i=\sum_j \frac{\partial \vec{r}_i}{\partial q_j}\delta q_j$
      and the generalised force $Q_j=\sum_i \vec{F}_i\cdot\frac{\partial \vec{r}_i}{\partial q_j}$,
      the inertial term becomes
      $$\sum_i \dot{\vec{p}}_i\cdot\frac{\partial \vec{r}_i}{\partial q_j}=\frac{d}{dt}\left(\frac{\partial T}{\partial \dot{q}_j}\right)-\frac{\partial T}{\partial q_j},$$
      where $d/dt$ acts on $\partial T/\partial\dot{q}_j$ only. For holonomic constraints the
      $\delta q_j$ are independent, so each coefficient vanishes:
      $$\frac{d}{dt}\left(\frac{\partial T}{\partial \dot{q}_j}\right)-\frac{\partial T}{\partial q_j}=Q_j.$$
      Option {{opt:2}} has the wrong sign, {{opt:1}} and {{opt:4}} differentiate with respect to $q_j$ instead
      of $\dot{q}_j$.
    topic: classical-mechanics/lagrange/equations
    bloom: remember
    difficulty: 2
    tags: [seed, lagrange-equations, generalised-force]
    source: {document: source/000_177a6ea2e813786c.txt, label: "(14)", position: 15, line: 1067}

  - id: cm-seed-16
    type: single_choice
    stem: The differential equation of motion for a simple pendulum is ____.
    options:
      - text: '$\ddot{\theta}+\frac{g}{l}\sin\theta=0$'
        correct: true
      - text: '$\theta+\frac{g}{l}\sin\theta=0$'
      - text: '$\ddot{\theta}+\frac{l}{g}\sin\theta=0$'
      - text: '$\ddot{\theta}+\frac{g}{l}\cos\theta=0$'
    explanation: |-
      With $\theta$ as generalised coordinate, $T=\frac{1}{2}ml^2\dot{\theta}^2$ (the speed is
      $v=l\omega=l\dot{\theta}$) and $V=mgl(1-\cos\theta)$, so
      $L=\frac{1}{2}ml^2\dot{\theta}^2-mgl(1-\cos\theta)$. Then
      $\partial L/\partial\dot{\theta}=ml^2\dot{\theta}$ and $\partial L/\partial\theta=-mgl\sin\theta$, and
      Lagrange's equation gives $ml^2\ddot{\theta}+mgl\sin\theta=0$, i.e.
      $$\ddot{\theta}+\frac{g}{l}\sin\theta=0.$$
      For small amplitude $\sin\theta\approx\theta$ and the motion is simple harmonic with
      $\omega_0=\sqrt{g/l}$. Option {{opt:3}} has the wrong dimensions.
    topic: classical-mechanics/lagrange/pendulum
    bloom: remember
    difficulty: 2
    tags: [seed, simple-pendulum, equation-of-motion]
    source: {document: source/000_177a6ea2e813786c.txt, label: "(15)", position: 16, line: 1074}

  - id: cm-seed-17
    type: single_choice
    stem: For a simple pendulum, the Lagrangian function $L$ is written as ____.
    options:
      - text: '$L=\frac{1}{2}ml^2\dot{\theta}^2+mgl(1-\cos\theta)$'
      - text: '$L=\frac{1}{2}ml^2\dot{\theta}^2-mgl(1-\cos\theta)$'
        correct: true
      - text: '$L=\frac{1}{2}ml^2\theta-mgl(1-\cos\theta)$'
      - text: '$L=\frac{1}{2}ml^2\theta^3-mgl(1-\cos\theta)$'
    explanation: |-
      The angle $\theta$ from the vertical is chosen as the generalised coordinate. The bob
      moves on a circle of radius $l$ with speed $v=l\omega=l\dot{\theta}$, so
      $T=\frac{1}{2}ml^2\dot{\theta}^2$. Measured from the lowest point, the bob is raised by
      $l-l\cos\theta$, so $V=mgl(1-\cos\theta)$. Hence
      $$L=T-V=\frac{1}{2}ml^2\dot{\theta}^2-mgl(1-\cos\theta).$$
      Option {{opt:1}} is $T+V$ (the energy), not the Lagrangian.
    topic: classical-mechanics/lagrange/pendulum
    bloom: remember
    difficulty: 2
    tags: [seed, simple-pendulum, lagrangian]
    source: {document: source/000_177a6ea2e813786c.txt, label: "(16)", position: 17, line: 1081}

  - id: cm-seed-18
    type: single_choice
    stem: The differential equation of motion of a harmonic oscillator is ____.
    options:
      - text: '$m\dot{x}+kx=0$'
      - text: '$m\ddot{x}-kx=0$'
      - text: '$mx+k\ddot{x}=0$'
      - text: '$m\ddot{x}+kx=0$'
        correct: true
    explanation: |-
      From $L=\frac{1}{2}m\dot{x}^2-\frac{1}{2}kx^2$: $\partial L/\partial\dot{x}=m\dot{x}$ and
      $\partial L/\partial x=-kx$, so Lagrange's equation gives
      $$\frac{d}{dt}(m\dot{x})+kx=0\quad\Rightarrow\quad m\ddot{x}+kx=0,$$
      simple harmonic motion with $\omega=\sqrt{k/m}$. Option {{opt:2}} would describe exponential
      run-away (a repulsive force), {{opt:1}} is first order, {{opt:3}} has the wrong dimensions.
    topic: classical-mechanics/lagrange/oscillator
    bloom: remember
    difficulty: 1
    tags: [seed, harmonic-oscillator, equation-of-motion]
    source: {document: source/000_177a6ea2e813786c.txt, label: "(17)", position: 18, line: 1088}

  - id: cm-seed-19
    type: single_choice
    stem: For a harmonic oscillator, the Lagrangian function $L$ is written as ____.
    options:
      - text: '$L=\frac{1}{2}m\dot{x}^2+\frac{kx^2}{2}$'
      - text: '$L=\frac{1}{2}m\ddot{x}^2-\frac{kx^2}{2}$'
      - text: '$L=\frac{1}{2}m\dot{x}^2-\frac{kx^2}{2}$'
        correct: true
      - text: '$L=\frac{1}{2}mx^2-\frac{k\ddot{x}^2}{2}$'
    explanation: |-
      $T=\frac{1}{2}m\dot{x}^2$. The restoring force $F=-kx$ gives
      $V=-\int F\,dx=\frac{1}{2}kx^2+C$, and choosing $V=0$ at the equilibrium position
      $x=0$ makes $C=0$ (a constant in $V$
      would not change the equation of motion anyway). So
      $$L=T-V=\frac{1}{2}m\dot{x}^2-\frac{1}{2}kx^2.$$
      Option {{opt:1}} is the total energy $T+V$.
    topic: classical-mechanics/lagrange/oscillator
    bloom: remember
    difficulty: 1
    tags: [seed, harmonic-oscillator, lagrangian]
    source: {document: source/000_177a6ea2e813786c.txt, label: "(18)", position: 19, line: 1095}

  - id: cm-seed-20
    type: single_choice
    stem: Atwood's machine is a ____ conservative system.
    options:
      - text: Holonomic
        correct: true
      - text: Non-holonomic
      - text: Scleronomous but not holonomic
      - text: Rheonomous
    explanation: |-
      The single constraint of Atwood's machine, that the string has constant length (the
      masses are at depths $x$ and $l-x$ below the pulley), is an equation among the
      coordinates, so the machine is **holonomic**, and gravity is conservative. The
      constraint does not contain the time, so the machine is also scleronomous, which
      rules out "rheonomous"; "scleronomous but not holonomic" is false because the
      constraint is holonomic.
    topic: classical-mechanics/lagrange/atwood
    bloom: understand
    difficulty: 2
    tags: [seed, atwood-machine, holonomic, reworded-seed]
    source: {document: source/000_177a6ea2e813786c.txt, label: "(19)", position: 20, line: 1102}

  - id: cm-seed-21
    type: single_choice
    stem: The differential equation of motion of Atwood's machine is ____.
    options:
      - text: '$\ddot{x}=\frac{(m_1+m_2)g}{(m_1+m_2)}$'
      - text: '$\ddot{x}=\frac{(m_1-m_2)g}{(m_1+m_2)}$'
        correct: true
      - text: '$\ddot{x}=\frac{(m_1+m_2)g}{(m_1-m_2)}$'
      - text: '$\dot{x}=\frac{(m_1-m_2)g}{(m_1+m_2)}$'
    explanation: |-
      With $x$ the depth of $m_1$ below the pulley (so $m_2$ is at depth $l-x$, where $l$ is
      the length of the hanging parts of the string), $T=\frac{1}{2}(m_1+m_2)\dot{x}^2$ and,
      with the zero of potential energy at the pulley, $V=-m_1gx-m_2g(l-x)$. Then
      $$L=\frac{1}{2}(m_1+m_2)\dot{x}^2+m_1gx+m_2g(l-x),$$
      $\partial L/\partial\dot{x}=(m_1+m_2)\dot{x}$, $\partial L/\partial x=(m_1-m_2)g$, and
      $$\ddot{x}=\frac{(m_1-m_2)g}{m_1+m_2}.$$
      Option {{opt:1}} simplifies to $g$ (free fall); {{opt:3}} exceeds $g$ in magnitude; {{opt:4}} is a
      velocity, not an acceleration.
    topic: classical-mechanics/lagrange/atwood
    bloom: remember
    difficulty: 2
    tags: [seed, atwood-machine, equation-of-motion]
    source: {document: source/000_177a6ea2e813786c.txt, label: "(20)", position: 21, line: 1109}
