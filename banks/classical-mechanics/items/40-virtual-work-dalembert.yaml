# Virtual displacement, the principle of virtual work and D'Alembert's principle.
# Hand-authored for this bank (CC-BY-4.0).
schema: quizgen-items/1
items:
  # ---------------------------------------------------------------- virtual work
  - id: cm-vw-01
    type: single_choice
    stem: A virtual displacement $\delta\vec{r}_i$ of a system is ____.
    options:
      - text: an imagined infinitesimal change of configuration consistent with the constraints at a fixed instant $t$ ($\delta t=0$)
        correct: true
      - text: the actual displacement $d\vec{r}_i$ of the particles during a time $dt$
        misconception: virtual-equals-actual
      - text: any finite displacement of the system, whether or not it respects the constraints
      - text: a displacement during which the constraints are allowed to move with time
    explanation: |-
      A virtual displacement is imaginary: the coordinates are changed by infinitesimal
      amounts consistent with the constraints as they are **at the given instant**, with time
      frozen. For $\vec{r}_i=\vec{r}_i(q_1,\ldots,q_n,t)$ this means
      $$\delta\vec{r}_i=\sum_j\frac{\partial\vec{r}_i}{\partial q_j}\delta q_j,$$
      with the sum over the coordinates $j$ and no
      $\frac{\partial\vec{r}_i}{\partial t}\delta t$ term. An actual displacement
      $d\vec{r}_i$ also contains $\frac{\partial\vec{r}_i}{\partial t}dt$ when the constraints
      move.
    topic: classical-mechanics/virtual-work
    bloom: understand
    difficulty: 2
    tags: [virtual-displacement, seed-fix]

  - id: cm-vw-02
    type: numeric
    stem: |-
      A light rigid lever is pivoted at a fixed fulcrum. A load of weight $45\ \mathrm{N}$
      hangs at $0.35\ \mathrm{m}$ from the fulcrum on one side. Using the principle of virtual
      work, find the vertical force needed at $1.4\ \mathrm{m}$ on the other side to hold the
      lever horizontal in equilibrium.
    answer: {value: 11.25, tolerance_rel: 0.01, unit: N, sig_figs: 3}
    explanation: |-
      Give the lever a virtual rotation $\delta\theta$. The load rises by $0.35\,\delta\theta$
      and the effort end falls by $1.4\,\delta\theta$. The reaction at the fulcrum does no
      virtual work (its point does not move), so
      $$\sum_i\vec{F}_i^{(a)}\cdot\delta\vec{r}_i=F\,(1.4\,\delta\theta)-45\,(0.35\,\delta\theta)=0\quad\Rightarrow\quad F=\frac{45\times 0.35}{1.4}=11.25\ \mathrm{N}.$$
    topic: classical-mechanics/virtual-work
    bloom: apply
    difficulty: 2
    tags: [virtual-work, lever, equilibrium]

  - id: cm-vw-03
    type: numeric
    stem: |-
      A block of weight $50\ \mathrm{N}$ rests on a smooth plane inclined at $30^\circ$ to the
      horizontal and is held in equilibrium by a **horizontal** force $P$. Use the principle of
      virtual work to find $P$.
    answer: {value: 28.87, tolerance_rel: 0.01, unit: N, sig_figs: 3}
    explanation: |-
      Let the block move a virtual distance $\delta s$ up the plane. The normal reaction is
      perpendicular to $\delta s$ and does no virtual work. The horizontal force does work
      $P\cos 30^\circ\,\delta s$ and gravity $-W\sin 30^\circ\,\delta s$, so
      $$(P\cos 30^\circ-W\sin 30^\circ)\,\delta s=0\quad\Rightarrow\quad P=W\tan 30^\circ=50\times 0.5774=28.9\ \mathrm{N}.$$
    topic: classical-mechanics/virtual-work
    bloom: apply
    difficulty: 3
    tags: [virtual-work, inclined-plane]

  - id: cm-vw-04
    type: true_false
    stem: The force of sliding friction between a block and a fixed rough surface is a force of constraint that does no virtual work.
    answer: {value: false}
    explanation: |-
      False. Friction acts *along* the surface, parallel to any virtual displacement that
      respects the constraint, so $\vec{f}\cdot\delta\vec{r}\neq 0$. The principle of virtual
      work $\sum_i\vec{F}_i^{(a)}\cdot\delta\vec{r}_i=0$ assumes the net virtual work of the
      constraint forces is zero, which holds for smooth surfaces, rigid bodies and
      inextensible strings, so friction must be counted among the applied forces.
    topic: classical-mechanics/virtual-work
    bloom: understand
    difficulty: 2
    tags: [friction, constraint-forces]

  - id: cm-vw-05
    type: multiple_choice
    stem: Which of these forces of constraint do zero (net) virtual work? Select all that apply.
    options:
      - text: the normal reaction of a fixed smooth surface on a particle sliding on it
        correct: true
        fraction: 34
      - text: the tensions at the two ends of a light inextensible string joining two particles
        correct: true
        fraction: 33
      - text: the internal forces that keep the particles of a rigid body at fixed distances
        correct: true
        fraction: 33
      - text: the kinetic friction force on a block sliding over a fixed rough floor
        fraction: -100
    explanation: |-
      * Smooth surface: the reaction is normal, the virtual displacement tangent, so
        $\vec{f}\cdot\delta\vec{r}=0$.
      * Inextensible string: the two tensions are equal and opposite along the string, and
        the ends have equal components of displacement along it; their works cancel.
      * Rigid body: $\vec{F}_{ij}\cdot(\delta\vec{r}_i-\delta\vec{r}_j)=0$ because
        $\vec{F}_{ij}\parallel\vec{r}_i-\vec{r}_j$ and $r_{ij}$ cannot change.
      * Kinetic friction is tangent to the surface and does work.
    topic: classical-mechanics/virtual-work
    bloom: analyze
    difficulty: 3
    tags: [constraint-forces, virtual-work]

  # ---------------------------------------------------------------- D'Alembert
  - id: cm-da-01
    type: single_choice
    stem: D'Alembert's principle turns the problem of dynamics into one of statics by ____.
    options:
      - text: adding the reversed effective force $-\dot{\vec{p}}_i$ to the actual force on each particle
        correct: true
      - text: setting the acceleration of every particle equal to zero
      - text: replacing the applied forces by the forces of constraint
      - text: 'adding the effective force $+\dot{\vec{p}}_i$ to the actual force on each particle'
        misconception: sign-of-inertial-force
    explanation: |-
      Newton's law $\vec{F}_i=\dot{\vec{p}}_i$ is rewritten as $\vec{F}_i+(-\dot{\vec{p}}_i)=0$: each
      particle is in "equilibrium" under the actual force and the reversed effective force
      $-\dot{\vec{p}}_i$. The principle of virtual work then gives
      $$\sum_i\left(\vec{F}_i^{(a)}-\dot{\vec{p}}_i\right)\cdot\delta\vec{r}_i=0.$$
    topic: classical-mechanics/dalembert
    bloom: understand
    difficulty: 2
    tags: [dalembert, reversed-effective-force, seed-fix]

  - id: cm-da-02
    type: true_false
    stem: 'D''Alembert''s principle, $\sum_i(\vec{F}_i^{(a)}-\dot{\vec{p}}_i)\cdot\delta\vec{r}_i=0$, contains the forces of constraint explicitly.'
    answer: {value: false}
    explanation: |-
      False. Writing $\vec{F}_i=\vec{F}_i^{(a)}+\vec{f}_i$ gives
      $\sum_i(\vec{F}_i^{(a)}-\dot{\vec{p}}_i)\cdot\delta\vec{r}_i+\sum_i\vec{f}_i\cdot\delta\vec{r}_i=0$, and for
      workless constraints the second sum vanishes. Only the applied forces remain, which is
      why the superscript $(a)$ can be dropped and why Lagrange's equations, derived from this
      principle, do not contain the forces of constraint.
    topic: classical-mechanics/dalembert
    bloom: understand
    difficulty: 2
    tags: [dalembert, constraint-forces]

  - id: cm-da-03
    type: numeric
    stem: |-
      A $5.0\ \mathrm{kg}$ mass hangs from a string in a lift that accelerates **upward** at
      $2.0\ \mathrm{m/s^2}$. Using D'Alembert's principle (treat the reversed effective force as
      an extra force) with $g=9.81\ \mathrm{m/s^2}$, find the tension in the string.
    answer: {value: 59.05, tolerance_rel: 0.01, unit: N, sig_figs: 3}
    explanation: |-
      Take upward as positive. The forces are the tension $T$ and the weight $-mg$; the
      reversed effective force is $-ma$ (downward, since $\ddot{y}=+a$). D'Alembert's
      equilibrium condition is
      $$T-mg-ma=0\quad\Rightarrow\quad T=m(g+a)=5.0\,(9.81+2.0)=59.1\ \mathrm{N}.$$
    topic: classical-mechanics/dalembert
    bloom: apply
    difficulty: 2
    tags: [dalembert, inertial-force, lift]

  - id: cm-da-04
    type: short_answer
    stem: In D'Alembert's principle, what is the term $-\dot{\vec{p}}_i$ called? (a few words)
    answer:
      accepted:
        - reversed effective force
        - the reversed effective force
        - reversed effective forces
        - reverse effective force
        - inertial force
        - inertia force
        - the inertial force
      case_sensitive: false
    explanation: |-
      It is the **reversed effective force** (also called the inertial force): $\dot{\vec{p}}_i=m_i\ddot{\vec{r}}_i$
      is the "effective force", and adding its negative to the actual force gives a system in
      equilibrium, $\vec{F}_i-\dot{\vec{p}}_i=0$.
    topic: classical-mechanics/dalembert
    bloom: remember
    difficulty: 1
    tags: [dalembert, reversed-effective-force]

  - id: cm-da-05
    type: essay
    stem: |-
      Explain how D'Alembert's principle extends the principle of virtual work from statics
      to dynamics. State the principle, explain why the forces of constraint drop out, and
      say for which kinds of constraint this is justified. Give one example where it is not.
    answer:
      grader_info: |-
        Expect: (1) virtual work for equilibrium, sum of F_i(a).dr_i = 0, constraint forces
        doing no virtual work; (2) Newton's law F_i - dp_i/dt = 0 read as equilibrium under
        the actual force plus the reversed effective force -dp_i/dt; (3) the principle
        sum (F_i(a) - dp_i/dt).dr_i = 0; (4) constraint forces drop out when their net virtual
        work is zero: smooth surfaces (normal force, tangent displacement), rigid bodies,
        inextensible strings; (5) counter-example: sliding friction. Bonus: the delta r_i are
        not independent, so the coefficients cannot be set to zero separately until one
        changes to independent generalised coordinates (leads to Lagrange's equations).
      min_words: 120
      max_words: 500
    explanation: |-
      In equilibrium $\sum_i\vec{F}_i\cdot\delta\vec{r}_i=0$; with $\vec{F}_i=\vec{F}_i^{(a)}+\vec{f}_i$ and
      workless constraints this is $\sum_i\vec{F}_i^{(a)}\cdot\delta\vec{r}_i=0$. D'Alembert writes
      Newton's law as $\vec{F}_i-\dot{\vec{p}}_i=0$, an "equilibrium" under the actual force and
      the reversed effective force, and so obtains
      $\sum_i(\vec{F}_i^{(a)}-\dot{\vec{p}}_i)\cdot\delta\vec{r}_i=0$. The constraint forces drop out when
      their net virtual work vanishes (smooth surfaces, rigid bodies, inextensible strings);
      sliding friction is the standard exception and must be treated as an applied force.
      Because the $\delta\vec{r}_i$ are linked by the constraints, one passes to independent
      generalised coordinates, which leads to Lagrange's equations.
    marks: 5
    topic: classical-mechanics/dalembert
    bloom: evaluate
    difficulty: 3
    tags: [dalembert, virtual-work, essay]
