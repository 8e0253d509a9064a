# Simple applications of the Lagrangian formulation: the simple pendulum, the linear
# harmonic oscillator and Atwood's machine.
# Hand-authored for this bank (CC-BY-4.0).
schema: quizgen-items/1
items:
  # ---------------------------------------------------------------- simple pendulum
  - id: cm-pe-01
    type: numeric
    stem: |-
      A simple pendulum of length $0.80\ \mathrm{m}$ performs small oscillations. Taking
      $g=9.81\ \mathrm{m/s^2}$, what is its period?
    answer: {value: 1.794, tolerance_rel: 0.01, unit: s, sig_figs: 3}
    explanation: |-
      For small amplitude $\sin\theta\approx\theta$ and Lagrange's equation becomes
      $\ddot{\theta}+\frac{g}{l}\theta=0$, simple harmonic motion with $\omega_0=\sqrt{g/l}$. So
      $$T=2\pi\sqrt{\frac{l}{g}}=2\pi\sqrt{\frac{0.80}{9.81}}=1.79\ \mathrm{s}.$$
    topic: classical-mechanics/lagrange/pendulum
    bloom: apply
    difficulty: 1
    tags: [simple-pendulum, period, small-oscillations]

  - id: cm-pe-02
    type: numeric
    stem: |-
      What length must a simple pendulum have for its small-oscillation period to be exactly
      $2.00\ \mathrm{s}$? Take $g=9.81\ \mathrm{m/s^2}$.
    answer: {value: 0.994, tolerance_rel: 0.01, unit: m, sig_figs: 3}
    explanation: |-
      From $T=2\pi\sqrt{l/g}$:
      $$l=\frac{gT^2}{4\pi^2}=\frac{9.81\times 2.00^2}{4\pi^2}=\frac{39.24}{39.48}=0.994\ \mathrm{m}.$$
    topic: classical-mechanics/lagrange/pendulum
    bloom: apply
    difficulty: 2
    tags: [simple-pendulum, seconds-pendulum]

  - id: cm-pe-03
    type: single_choice
    stem: 'For the pendulum Lagrangian $L=\frac{1}{2}ml^2\dot{\theta}^2-mgl(1-\cos\theta)$, the derivative $\frac{\partial L}{\partial\theta}$ is ____.'
    options:
      - text: '$-mgl\sin\theta$'
        correct: true
      - text: '$mgl\sin\theta$'
        misconception: sign-of-derivative-of-cos
      - text: '$ml^2\dot{\theta}$'
      - text: '$-mgl(1-\sin\theta)$'
    explanation: |-
      $\dot{\theta}$ and $\theta$ are independent variables of $L$, so the kinetic term gives
      nothing and $\frac{\partial}{\partial\theta}\left[-mgl(1-\cos\theta)\right]=-mgl\sin\theta$.
      ($ml^2\dot{\theta}$ is $\partial L/\partial\dot{\theta}$.) The kinetic term comes from
      $v=l\omega=l\dot{\theta}$.
    topic: classical-mechanics/lagrange/pendulum
    bloom: apply
    difficulty: 1
    tags: [simple-pendulum, partial-derivative, seed-fix]

  - id: cm-pe-04
    type: numeric
    stem: |-
      A simple pendulum of length $0.60\ \mathrm{m}$ is momentarily at rest at
      $\theta=25^\circ$ from the vertical. Using the exact equation of motion and
      $g=9.81\ \mathrm{m/s^2}$, what is its angular acceleration $\ddot{\theta}$ (with sign,
      $\theta$ positive on the side where the bob is)?
    answer: {value: -6.91, tolerance_rel: 0.01, unit: rad/s^2, sig_figs: 3}
    explanation: |-
      From $\ddot{\theta}+\frac{g}{l}\sin\theta=0$:
      $$\ddot{\theta}=-\frac{g}{l}\sin\theta=-\frac{9.81}{0.60}\sin 25^\circ=-16.35\times 0.4226=-6.91\ \mathrm{rad/s^2},$$
      directed back towards the vertical. The small-angle form would give
      $-16.35\times 0.436=-7.13\ \mathrm{rad/s^2}$, about $3\ \%$ too large.
    topic: classical-mechanics/lagrange/pendulum
    bloom: apply
    difficulty: 2
    tags: [simple-pendulum, angular-acceleration]

  - id: cm-pe-05
    type: true_false
    stem: 'The exact equation of motion of the simple pendulum, $\ddot{\theta}+\frac{g}{l}\sin\theta=0$, is a linear differential equation.'
    answer: {value: false}
    explanation: |-
      False. $\sin\theta$ is a non-linear function of $\theta$, so the equation is non-linear
      and its period depends on the amplitude. Only for small amplitude, $\sin\theta\approx\theta$,
      does it become the linear equation $\ddot{\theta}+\frac{g}{l}\theta=0$ of simple harmonic
      motion.
    topic: classical-mechanics/lagrange/pendulum
    bloom: understand
    difficulty: 1
    tags: [simple-pendulum, non-linear]

  # ---------------------------------------------------------------- harmonic oscillator
  - id: cm-ho-01
    type: numeric
    stem: |-
      A body of mass $0.30\ \mathrm{kg}$ attached to a spring of force constant
      $12\ \mathrm{N/m}$ oscillates on a smooth horizontal surface. What is the period of the
      oscillation?
    answer: {value: 0.9935, tolerance_rel: 0.01, unit: s, sig_figs: 3}
    explanation: |-
      $L=\frac{1}{2}m\dot{x}^2-\frac{1}{2}kx^2$ gives $m\ddot{x}+kx=0$, so
      $\omega=\sqrt{k/m}=\sqrt{12/0.30}=6.32\ \mathrm{rad/s}$ and
      $$T=\frac{2\pi}{\omega}=2\pi\sqrt{\frac{m}{k}}=0.993\ \mathrm{s}.$$
    topic: classical-mechanics/lagrange/oscillator
    bloom: apply
    difficulty: 1
    tags: [harmonic-oscillator, period]

  - id: cm-ho-02
    type: numeric
    stem: |-
      The oscillator of mass $0.30\ \mathrm{kg}$ on a spring of force constant $12\ \mathrm{N/m}$
      has amplitude $0.050\ \mathrm{m}$. What is its maximum speed?
    answer: {value: 0.3162, tolerance_rel: 0.01, unit: m/s, sig_figs: 3}
    explanation: |-
      The energy $T+V=\frac{1}{2}m\dot{x}^2+\frac{1}{2}kx^2$ is conserved; at the turning point it
      is $\frac{1}{2}kA^2$ and at $x=0$ it is $\frac{1}{2}mv_{max}^2$, so
      $$v_{max}=A\sqrt{\frac{k}{m}}=0.050\times 6.32=0.316\ \mathrm{m/s}.$$
    topic: classical-mechanics/lagrange/oscillator
    bloom: apply
    difficulty: 2
    tags: [harmonic-oscillator, energy]

  - id: cm-ho-03
    type: single_choice
    stem: |-
      A mass $m$ hangs from a vertical spring of force constant $k$; $y$ is the extension of
      the spring, measured downward. With $L=\frac{1}{2}m\dot{y}^2-\frac{1}{2}ky^2+mgy$, the
      equation of motion is ____.
    options:
      - text: '$m\ddot{y}+ky=mg$'
        correct: true
      - text: '$m\ddot{y}+ky=0$'
      - text: '$m\ddot{y}-ky=mg$'
      - text: '$m\ddot{y}+ky=-mg$'
    explanation: |-
      $\partial L/\partial\dot{y}=m\dot{y}$ and $\partial L/\partial y=-ky+mg$, so
      $m\ddot{y}+ky=mg$. Gravity only shifts the equilibrium to $y_0=mg/k$: with
      $u=y-y_0$ the equation becomes $m\ddot{u}+ku=0$, the same oscillation with
      $\omega=\sqrt{k/m}$.
    topic: classical-mechanics/lagrange/oscillator
    bloom: apply
    difficulty: 3
    tags: [harmonic-oscillator, vertical-spring]

  - id: cm-ho-04
    type: true_false
    stem: 'In $V=\frac{1}{2}kx^2+C$ for the harmonic oscillator, choosing a different constant $C$ changes the equation of motion.'
    answer: {value: false}
    explanation: |-
      False. Only $\partial L/\partial x=-kx$ enters Lagrange's equation, and a constant has zero
      derivative, so $m\ddot{x}+kx=0$ for every $C$. The chapter takes $C=0$ by choosing the
      potential energy $V=0$ at the equilibrium position $x=0$.
    topic: classical-mechanics/lagrange/oscillator
    bloom: understand
    difficulty: 1
    tags: [harmonic-oscillator, potential-zero, seed-fix]

  # ---------------------------------------------------------------- Atwood's machine
  - id: cm-at-01
    type: numeric
    stem: |-
      In an Atwood's machine with a light frictionless pulley, $m_1=3.5\ \mathrm{kg}$ and
      $m_2=2.5\ \mathrm{kg}$. Taking $g=9.81\ \mathrm{m/s^2}$, what is the magnitude of the
      acceleration of the masses?
    answer: {value: 1.635, tolerance_rel: 0.01, unit: m/s^2, sig_figs: 3}
    explanation: |-
      From Lagrange's equation,
      $$\ddot{x}=\frac{(m_1-m_2)g}{m_1+m_2}=\frac{(3.5-2.5)\times 9.81}{6.0}=1.64\ \mathrm{m/s^2},$$
      with $m_1$ moving down.
    topic: classical-mechanics/lagrange/atwood
    bloom: apply
    difficulty: 1
    tags: [atwood-machine, acceleration]

  - id: cm-at-02
    type: numeric
    stem: |-
      For the same Atwood's machine ($m_1=3.5\ \mathrm{kg}$, $m_2=2.5\ \mathrm{kg}$, light
      frictionless pulley, $g=9.81\ \mathrm{m/s^2}$), what is the tension in the string?
    answer: {value: 28.61, tolerance_rel: 0.01, unit: N, sig_figs: 3}
    explanation: |-
      The Lagrangian method eliminates the tension (a force of constraint), so apply Newton's
      law to $m_2$, which accelerates upward at $a=\frac{(m_1-m_2)g}{m_1+m_2}=1.635\ \mathrm{m/s^2}$:
      $$T=m_2(g+a)=\frac{2m_1m_2g}{m_1+m_2}=\frac{2\times 3.5\times 2.5\times 9.81}{6.0}=28.6\ \mathrm{N}.$$
      Check with $m_1$: $m_1(g-a)=3.5\times 8.175=28.6\ \mathrm{N}$.
    topic: classical-mechanics/lagrange/atwood
    bloom: apply
    difficulty: 2
    tags: [atwood-machine, tension, constraint-force]

  - id: cm-at-03
    type: numeric
    stem: |-
      The Atwood's machine ($m_1=3.5\ \mathrm{kg}$, $m_2=2.5\ \mathrm{kg}$, light frictionless
      pulley, $g=9.81\ \mathrm{m/s^2}$) is released from rest. What is the speed of the masses
      after $m_1$ has descended $0.80\ \mathrm{m}$?
    answer: {value: 1.617, tolerance_rel: 0.01, unit: m/s, sig_figs: 3}
    explanation: |-
      Energy conservation: $\frac{1}{2}(m_1+m_2)v^2=(m_1-m_2)gd$, or equivalently $v^2=2ad$
      with the constant acceleration $a=\frac{(m_1-m_2)g}{m_1+m_2}$:
      $$v=\sqrt{\frac{2(m_1-m_2)gd}{m_1+m_2}}=\sqrt{\frac{2\times 1.0\times 9.81\times 0.80}{6.0}}=1.62\ \mathrm{m/s}.$$
    topic: classical-mechanics/lagrange/atwood
    bloom: apply
    difficulty: 2
    tags: [atwood-machine, energy-conservation]

  - id: cm-at-04
    type: single_choice
    stem: If the pulley of an Atwood's machine has radius $a$ and moment of inertia $I$ about its axle (the string does not slip), the acceleration becomes ____.
    options:
      - text: '$\ddot{x}=\frac{(m_1-m_2)g}{m_1+m_2+I/a^2}$'
        correct: true
      - text: '$\ddot{x}=\frac{(m_1-m_2)g}{m_1+m_2}$'
      - text: '$\ddot{x}=\frac{(m_1-m_2)g+I/a^2}{m_1+m_2}$'
      - text: '$\ddot{x}=\frac{(m_1-m_2)g}{m_1+m_2-I/a^2}$'
    explanation: |-
      The pulley turns with $\dot{\phi}=\dot{x}/a$, adding $\frac{1}{2}I\dot{\phi}^2=\frac{1}{2}\frac{I}{a^2}\dot{x}^2$
      to the kinetic energy: $T=\frac{1}{2}\left(m_1+m_2+\frac{I}{a^2}\right)\dot{x}^2$, while $V$ is unchanged.
      Lagrange's equation gives $\left(m_1+m_2+I/a^2\right)\ddot{x}=(m_1-m_2)g$. The chapter's result is
      the limit $I\to 0$ (a light pulley, whose radius then only shortens the hanging length
      of string by $\pi a$).
    topic: classical-mechanics/lagrange/atwood
    bloom: analyze
    difficulty: 4
    tags: [atwood-machine, moment-of-inertia, seed-fix]

  - id: cm-at-05
    type: true_false
    stem: |-
      In Atwood's machine let $x$ be the distance of $m_1$ below the pulley, so that $m_2$ is at
      $l-x$ below it. With the zero of potential energy at the pulley,
      $V=-m_1gx-m_2g(l-x)$.
    answer: {value: true}
    explanation: |-
      True. Both distances are measured *downward* from the pulley, and a mass at depth $d$
      below the reference level has $V=-mgd$. This is the chapter's expression, and it gives
      $\partial L/\partial x=(m_1-m_2)g$, so $m_1$ accelerates downward when $m_1>m_2$, as it
      should.
    topic: classical-mechanics/lagrange/atwood
    bloom: understand
    difficulty: 2
    tags: [atwood-machine, potential-energy, sign-convention]
