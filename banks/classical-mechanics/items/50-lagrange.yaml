# Lagrange's equations: the general form with generalised forces, the conservative case
# L = T - V, and velocity-dependent (generalised) potentials.
# Hand-authored for this bank (CC-BY-4.0).
schema: quizgen-items/1
items:
  - id: cm-le-01
    type: single_choice
    stem: |-
      A particle moves in a plane under a central potential, with
      $L=\frac{1}{2}m\left(\dot{r}^2+r^2\dot{\theta}^2\right)-V(r)$. Which quantity is
      conserved because $\theta$ does not appear in $L$?
    options:
      - text: '$mr^2\dot{\theta}$'
        correct: true
      - text: '$m\dot{r}$'
      - text: '$mr\dot{\theta}^2$'
      - text: '$mr\dot{\theta}$'
    explanation: |-
      The Lagrange equation for $\theta$ is
      $\frac{d}{dt}\left(\frac{\partial L}{\partial\dot{\theta}}\right)-\frac{\partial L}{\partial\theta}=0$ with
      $\partial L/\partial\theta=0$, so $p_\theta=\partial L/\partial\dot{\theta}=mr^2\dot{\theta}$ is
      constant: the angular momentum about the centre. $m\dot{r}$ is not conserved because
      $\partial L/\partial r=mr\dot{\theta}^2-V'(r)\neq 0$, and $mr\dot{\theta}$ (the transverse
      linear momentum) and $mr\dot{\theta}^2$ change whenever $r$ changes while $mr^2\dot{\theta}$
      stays fixed.
    topic: classical-mechanics/lagrange/equations
    bloom: apply
    difficulty: 3
    tags: [cyclic-coordinate, central-force, angular-momentum]

  - id: cm-le-02
    type: numeric
    stem: |-
      For a simple pendulum (bob mass $0.50\ \mathrm{kg}$, length $0.80\ \mathrm{m}$) with the
      angle $\theta$ from the vertical as generalised coordinate, find the generalised force
      $Q_\theta=\sum_i\vec{F}_i\cdot\frac{\partial\vec{r}_i}{\partial\theta}$ due to gravity at
      $\theta=30^\circ$. Take $g=9.81\ \mathrm{m/s^2}$ and give the sign.
    answer: {value: -1.962, tolerance_rel: 0.01, unit: N m, sig_figs: 3}
    explanation: |-
      With $x=l\sin\theta$ (horizontal) and $y=-l\cos\theta$ (vertical, up positive),
      $\partial\vec{r}/\partial\theta=(l\cos\theta, l\sin\theta)$ and $\vec{F}=(0,-mg)$, so
      $$Q_\theta=-mgl\sin\theta=-0.50\times 9.81\times 0.80\times\sin 30^\circ=-1.96\ \mathrm{N\,m}.$$
      Equivalently $Q_\theta=-\partial V/\partial\theta$ with $V=mgl(1-\cos\theta)$. The
      generalised force is a sum over particles only, $Q_j=\sum_i$, and for an angle it has the dimension of a torque.
    topic: classical-mechanics/lagrange/equations
    bloom: apply
    difficulty: 3
    tags: [generalised-force, pendulum, seed-fix]

  - id: cm-le-03
    type: multiple_choice
    stem: Which statements about Lagrange's equations $\frac{d}{dt}\left(\frac{\partial L}{\partial\dot{q}_j}\right)-\frac{\partial L}{\partial q_j}=0$ are true? Select all that apply.
    options:
      - text: They have the same form in every set of generalised coordinates.
        correct: true
        fraction: 34
      - text: The forces of (workless) constraint do not appear in them.
        correct: true
        fraction: 33
      - text: In this form they require the $q_j$ to be independent, i.e. holonomic constraints.
        correct: true
        fraction: 33
      - text: They are valid only in Cartesian coordinates.
        fraction: -50
      - text: 'The Lagrangian is $L=T+V$.'
        misconception: lagrangian-is-energy
        fraction: -50
    explanation: |-
      The derivation from D'Alembert's principle works for any generalised coordinates, so
      the equations are form-invariant; the workless constraint forces dropped out of
      D'Alembert's principle; and setting each coefficient of $\delta q_j$ to zero needs
      independent $\delta q_j$, which holonomic constraints allow. $L=T-V$, not $T+V$ (that is
      the energy for a scleronomous system).
    topic: classical-mechanics/lagrange/equations
    bloom: understand
    difficulty: 3
    tags: [lagrange-equations, generalised-coordinates]

  - id: cm-le-04
    type: single_choice
    stem: A particle of charge $q$ moves in an electromagnetic field with scalar potential $\phi$ and vector potential $\vec{A}$. Which generalised (velocity-dependent) potential $U$ gives the Lorentz force through $L=T-U$?
    options:
      - text: '$U=q\phi-q\vec{A}\cdot\vec{v}$'
        correct: true
      - text: '$U=q\phi+q\vec{A}\cdot\vec{v}$'
      - text: '$U=q\phi$'
      - text: '$U=q\vec{v}\times\vec{A}$'
    explanation: |-
      With $U=q\phi-q\vec{A}\cdot\vec{v}$, the generalised force
      $Q_j=-\frac{\partial U}{\partial q_j}+\frac{d}{dt}\left(\frac{\partial U}{\partial\dot{q}_j}\right)$
      reproduces $\vec{F}=q(\vec{E}+\vec{v}\times\vec{B})$ with $\vec{E}=-\nabla\phi-\partial\vec{A}/\partial t$
      and $\vec{B}=\nabla\times\vec{A}$, so $L=\frac{1}{2}mv^2-q\phi+q\vec{A}\cdot\vec{v}$. $U$ must be
      a scalar, which rules out the cross product.
    topic: classical-mechanics/lagrange/equations
    bloom: understand
    difficulty: 4
    tags: [generalised-potential, lorentz-force, velocity-dependent-potential]

  - id: cm-le-05
    type: true_false
    stem: A system whose forces come from a velocity-dependent (generalised) potential $U(q_j,\dot{q}_j)$ is necessarily non-conservative.
    answer: {value: false}
    explanation: |-
      False.
      A charge in a static magnetic field has $U=-q\vec{A}\cdot\vec{v}$, yet the magnetic force
      $q\vec{v}\times\vec{B}$ is perpendicular to $\vec{v}$ and does no work, so the kinetic
      energy (with $q\phi$ if an electrostatic field is present) is conserved. When $L$ has no
      explicit time dependence, the energy function
      $h=\sum_j\dot{q}_j\frac{\partial L}{\partial\dot{q}_j}-L$ is conserved even with a
      generalised potential.
    topic: classical-mechanics/lagrange/equations
    bloom: evaluate
    difficulty: 4
    tags: [generalised-potential, conservation, seed-fix]

  - id: cm-le-06
    type: short_answer
    stem: A generalised coordinate that does not appear in the Lagrangian (only its velocity does) is called a ____ coordinate. (one word)
    answer:
      accepted: [cyclic, ignorable, cyclic coordinate, ignorable coordinate]
      case_sensitive: false
    explanation: |-
      A **cyclic** (or ignorable) coordinate: if $\partial L/\partial q_k=0$, Lagrange's equation
      gives $\frac{d}{dt}\left(\frac{\partial L}{\partial\dot{q}_k}\right)=0$, so the conjugate momentum
      $p_k=\partial L/\partial\dot{q}_k$ is conserved. Example: $\theta$ for a central force,
      $p_\theta=mr^2\dot{\theta}$.
    topic: classical-mechanics/lagrange/equations
    bloom: remember
    difficulty: 2
    tags: [cyclic-coordinate, conjugate-momentum]

  - id: cm-le-07
    type: essay
    stem: |-
      Derive the general form of Lagrange's equations,
      $\frac{d}{dt}\left(\frac{\partial T}{\partial\dot{q}_j}\right)-\frac{\partial T}{\partial q_j}=Q_j$,
      from D'Alembert's principle for a system with holonomic constraints. State clearly the
      two identities you use and where the holonomic assumption enters. Then obtain the form
      for a conservative system.
    answer:
      grader_info: |-
        Key steps: r_i = r_i(q, t); v_i = sum_j (dr_i/dq_j) qdot_j + dr_i/dt (sum over j;
        the coefficient of dr_i/dq_j is dq_j/dt, not a partial derivative); delta r_i =
        sum_j (dr_i/dq_j) delta q_j (no delta t term); Q_j = sum_i F_i . dr_i/dq_j (sum over i
        only); sum_i m_i rddot_i . dr_i/dq_j = d/dt(m_i v_i . dr_i/dq_j) - m_i v_i . d/dt(dr_i/dq_j)
        (velocity v_i = rdot_i, not r_i); identities dv_i/dqdot_j = dr_i/dq_j and
        d/dt(dr_i/dq_j) = dv_i/dq_j; result sum_j [d/dt(dT/dqdot_j) - dT/dq_j - Q_j] delta q_j = 0
        with d/dt acting on dT/dqdot_j only; holonomic -> independent delta q_j -> each
        bracket zero. Conservative: Q_j = -dV/dq_j, V independent of qdot, L = T - V.
      min_words: 150
    explanation: |-
      With $\vec{r}_i=\vec{r}_i(q_1,\ldots,q_n,t)$:
      $\vec{v}_i=\sum_j\frac{\partial\vec{r}_i}{\partial q_j}\dot{q}_j+\frac{\partial\vec{r}_i}{\partial t}$ and
      $\delta\vec{r}_i=\sum_j\frac{\partial\vec{r}_i}{\partial q_j}\delta q_j$. D'Alembert's principle
      $\sum_i(\vec{F}_i-\dot{\vec{p}}_i)\cdot\delta\vec{r}_i=0$ becomes
      $\sum_j\left[Q_j-\sum_i m_i\ddot{\vec{r}}_i\cdot\frac{\partial\vec{r}_i}{\partial q_j}\right]\delta q_j=0$ with
      $Q_j=\sum_i\vec{F}_i\cdot\frac{\partial\vec{r}_i}{\partial q_j}$. Using
      $m_i\ddot{\vec{r}}_i\cdot\frac{\partial\vec{r}_i}{\partial q_j}=\frac{d}{dt}\left(m_i\dot{\vec{r}}_i\cdot\frac{\partial\vec{r}_i}{\partial q_j}\right)-m_i\dot{\vec{r}}_i\cdot\frac{d}{dt}\frac{\partial\vec{r}_i}{\partial q_j}$
      and the identities $\frac{\partial\vec{v}_i}{\partial\dot{q}_j}=\frac{\partial\vec{r}_i}{\partial q_j}$,
      $\frac{d}{dt}\frac{\partial\vec{r}_i}{\partial q_j}=\frac{\partial\vec{v}_i}{\partial q_j}$, the bracket
      is $Q_j-\frac{d}{dt}\left(\frac{\partial T}{\partial\dot{q}_j}\right)+\frac{\partial T}{\partial q_j}$. For
      holonomic constraints the $\delta q_j$ are independent, so each bracket vanishes. If
      $\vec{F}_i=-\nabla_i V$ then $Q_j=-\partial V/\partial q_j$ and, since $V$ does not depend on
      $\dot{q}_j$, $\frac{d}{dt}\left(\frac{\partial L}{\partial\dot{q}_j}\right)-\frac{\partial L}{\partial q_j}=0$ with
      $L=T-V$.
    marks: 8
    topic: classical-mechanics/lagrange/equations
    bloom: create
    difficulty: 4
    tags: [derivation, lagrange-equations, dalembert, essay, seed-fix]

  - id: cm-le-08
    type: single_choice
    stem: 'In the derivation of Lagrange''s equations, the identity $\frac{\partial\vec{v}_i}{\partial\dot{q}_j}=\frac{\partial\vec{r}_i}{\partial q_j}$ follows from ____.'
    options:
      - text: 'the velocity $\vec{v}_i=\sum_j\frac{\partial\vec{r}_i}{\partial q_j}\dot{q}_j+\frac{\partial\vec{r}_i}{\partial t}$, which is linear in the $\dot{q}_j$'
        correct: true
      - text: Newton's third law
      - text: the principle of virtual work
      - text: 'the conservation of energy, $T+V=$ constant'
    explanation: |-
      Differentiating $\vec{r}_i(q_1,\ldots,q_n,t)$ by the chain rule gives
      $\vec{v}_i=\sum_j\frac{\partial\vec{r}_i}{\partial q_j}\frac{dq_j}{dt}+\frac{\partial\vec{r}_i}{\partial t}$,
      where $dq_j/dt=\dot{q}_j$. The coefficients
      $\partial\vec{r}_i/\partial q_j$ and $\partial\vec{r}_i/\partial t$ depend on $q$ and $t$ only, so
      differentiating with respect to $\dot{q}_j$ picks out $\partial\vec{r}_i/\partial q_j$.
    topic: classical-mechanics/lagrange/equations
    bloom: understand
    difficulty: 3
    tags: [derivation, generalised-velocity, seed-fix]

  - id: cm-le-09
    type: matching
    stem: Match each Lagrangian with the equation of motion it gives.
    answer:
      pairs:
        - prompt: '$L=\frac{1}{2}m\dot{x}^2-\frac{1}{2}kx^2$'
          match: '$m\ddot{x}+kx=0$'
        - prompt: '$L=\frac{1}{2}ml^2\dot{\theta}^2+mgl\cos\theta$'
          match: '$\ddot{\theta}+\frac{g}{l}\sin\theta=0$'
        - prompt: '$L=\frac{1}{2}(m_1+m_2)\dot{x}^2+(m_1-m_2)gx$'
          match: '$(m_1+m_2)\ddot{x}=(m_1-m_2)g$'
        - prompt: '$L=\frac{1}{2}m\dot{z}^2-mgz$'
          match: '$\ddot{z}=-g$'
      distractors: ['$m\ddot{x}-kx=0$']
    explanation: |-
      Apply $\frac{d}{dt}\left(\frac{\partial L}{\partial\dot{q}}\right)=\frac{\partial L}{\partial q}$:
      * oscillator: $m\ddot{x}=-kx$;
      * pendulum (the constant $-mgl$ of $V=mgl(1-\cos\theta)$ dropped; constants
        in $L$ do not matter): $ml^2\ddot{\theta}=-mgl\sin\theta$;
      * Atwood's machine (constant $m_2gl$ dropped): $(m_1+m_2)\ddot{x}=(m_1-m_2)g$;
      * vertical free fall with $z$ upward: $m\ddot{z}=-mg$.
    topic: classical-mechanics/lagrange/equations
    bloom: apply
    difficulty: 2
    tags: [lagrangian, equations-of-motion]
