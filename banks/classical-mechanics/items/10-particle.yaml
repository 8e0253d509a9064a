# Mechanics of a single particle: linear momentum, angular momentum and torque,
# the work-energy theorem, conservative forces and potential, conservation of energy.
# Hand-authored for this bank (CC-BY-4.0).
schema: quizgen-items/1
items:
  # ---------------------------------------------------------------- linear momentum
  - id: cm-lm-01
    type: numeric
    stem: |-
      A particle of mass $2.0\ \mathrm{kg}$ moves in a straight line at $3.0\ \mathrm{m/s}$. A
      constant force of $4.0\ \mathrm{N}$ then acts on it along its direction of motion for
      $2.5\ \mathrm{s}$. What is the magnitude of its linear momentum at the end of that time?
    answer: {value: 16.0, tolerance_rel: 0.01, unit: kg m/s, sig_figs: 2}
    explanation: |-
      Newton's second law in momentum form, $\vec{F}=d\vec{p}/dt$, integrates for a constant
      force to $\Delta p=F\,\Delta t$:
      $$p_2=p_1+F\,\Delta t=(2.0)(3.0)+(4.0)(2.5)=6.0+10.0=16\ \mathrm{kg\,m/s}.$$
    topic: classical-mechanics/particle/linear-momentum
    bloom: apply
    difficulty: 1
    tags: [impulse, newton-second-law]

  - id: cm-lm-02
    type: true_false
    stem: A particle moving in a circle at constant speed has constant linear momentum.
    answer: {value: false}
    explanation: |-
      False. Linear momentum $\vec{p}=m\vec{v}$ is a **vector**; on a circle the direction of
      $\vec{v}$ changes continuously, so $\vec{p}$ changes even though $|\vec{p}|=mv$ is constant.
      The rate of change is the centripetal force, $|d\vec{p}/dt|=mv^2/r\neq 0$. Momentum is
      conserved only when the total force is zero.
    topic: classical-mechanics/particle/linear-momentum
    bloom: understand
    difficulty: 1
    tags: [momentum-vector, circular-motion]

  - id: cm-lm-03
    type: numeric
    stem: |-
      A ball of mass $0.15\ \mathrm{kg}$ strikes a wall at right angles with speed
      $20\ \mathrm{m/s}$ and rebounds along the same line with speed $15\ \mathrm{m/s}$. The
      contact lasts $0.010\ \mathrm{s}$. What is the magnitude of the average force exerted by
      the wall on the ball?
    answer: {value: 525.0, tolerance_rel: 0.01, unit: N, sig_figs: 3}
    explanation: |-
      Take the rebound direction as positive. The change of momentum is
      $$\Delta p=m v_2-m v_1=0.15\,(15)-0.15\,(-20)=0.15\times 35=5.25\ \mathrm{kg\,m/s}.$$
      From $\vec{F}=d\vec{p}/dt$, the average force is
      $\bar{F}=\Delta p/\Delta t=5.25/0.010=525\ \mathrm{N}$. Forgetting that the velocity
      reverses (using $20-15$) gives the wrong answer $75\ \mathrm{N}$.
    topic: classical-mechanics/particle/linear-momentum
    bloom: apply
    difficulty: 2
    tags: [impulse, average-force, sign-convention]

  - id: cm-lm-04
    type: single_choice
    stem: |-
      Newton's second law in the form $\vec{F}=\frac{d\vec{p}}{dt}$ reduces to
      $\vec{F}=m\vec{a}$ when ____.
    options:
      - text: the mass of the particle is constant
        correct: true
      - text: the force is conservative
        misconception: force-type-irrelevant
      - text: the velocity is constant
        feedback: With constant velocity $\vec{a}=0$ and the law just says $\vec{F}=0$.
      - text: the motion is in a straight line
    explanation: |-
      $\frac{d\vec{p}}{dt}=\frac{d(m\vec{v})}{dt}=m\frac{d\vec{v}}{dt}+\vec{v}\frac{dm}{dt}$.
      The last term vanishes only if $dm/dt=0$, i.e. for **constant mass**; then
      $\vec{F}=m\vec{a}$. The chapter uses this step, $\frac{d(mv)}{dt}=m\frac{dv}{dt}$, in the
      work-energy derivation.
    topic: classical-mechanics/particle/linear-momentum
    bloom: understand
    difficulty: 2
    tags: [newton-second-law, variable-mass]

  # ---------------------------------------------------------------- angular momentum
  - id: cm-am-01
    type: numeric
    stem: |-
      A particle of mass $0.50\ \mathrm{kg}$ is at $\vec{r}=(2.0\,\hat{i})\ \mathrm{m}$ and
      moves with velocity $\vec{v}=(1.5\,\hat{i}+3.0\,\hat{j})\ \mathrm{m/s}$. What is the
      $z$-component of its angular momentum about the origin?
    answer: {value: 3.0, tolerance_rel: 0.01, unit: kg m^2/s, sig_figs: 2}
    explanation: |-
      $\vec{L}=\vec{r}\times\vec{p}=m\,\vec{r}\times\vec{v}$, so
      $$L_z=m\,(x v_y-y v_x)=0.50\,(2.0\times 3.0-0\times 1.5)=3.0\ \mathrm{kg\,m^2/s}.$$
      The component of $\vec{v}$ along $\vec{r}$ ($1.5\,\hat{i}$) contributes nothing, since
      $\hat{i}\times\hat{i}=0$.
    topic: classical-mechanics/particle/angular-momentum
    bloom: apply
    difficulty: 2
    tags: [cross-product, angular-momentum]

  - id: cm-am-02
    type: single_choice
    stem: The torque about the origin O of a force $\vec{F}$ acting on a particle at position $\vec{r}$ is ____.
    options:
      - text: '$\vec{\tau}=\vec{r}\times\vec{F}$'
        correct: true
      - text: '$\vec{\tau}=\vec{r}\times\vec{p}$'
        misconception: torque-as-r-cross-p
        feedback: '$\vec{r}\times\vec{p}$ is the angular momentum $\vec{L}$, not the torque.'
      - text: '$\vec{\tau}=\vec{F}\times\vec{r}$'
        misconception: cross-product-order
      - text: '$\tau=\vec{r}\cdot\vec{F}$'
    explanation: |-
      Torque is the moment of force, $\vec{\tau}=\vec{r}\times\vec{F}$ ($\vec{r}\times\vec{p}$ is the angular momentum). Differentiating
      $\vec{L}=\vec{r}\times\vec{p}$ gives
      $\frac{d\vec{L}}{dt}=\vec{v}\times m\vec{v}+\vec{r}\times\dot{\vec{p}}=\vec{r}\times\vec{F}=\vec{\tau}$.
      Reversing the order, $\vec{F}\times\vec{r}=-\vec{\tau}$, flips the sign, and the dot
      product is a scalar, not a moment.
    topic: classical-mechanics/particle/angular-momentum
    bloom: remember
    difficulty: 1
    tags: [torque, seed-fix]

  - id: cm-am-03
    type: numeric
    stem: |-
      A force of magnitude $12\ \mathrm{N}$ acts at a point whose position vector from the
      origin has length $0.40\ \mathrm{m}$; the angle between the position vector and the
      force is $35^\circ$. What is the magnitude of the torque about the origin?
    answer: {value: 2.753, tolerance_rel: 0.01, unit: N m, sig_figs: 3}
    explanation: |-
      $|\vec{\tau}|=|\vec{r}\times\vec{F}|=rF\sin\alpha=0.40\times 12\times\sin 35^\circ=4.8\times 0.5736=2.75\ \mathrm{N\,m}.$
      Only the component of the force perpendicular to $\vec{r}$ produces torque.
    topic: classical-mechanics/particle/angular-momentum
    bloom: apply
    difficulty: 1
    tags: [torque, cross-product]

  - id: cm-am-04
    type: true_false
    stem: |-
      A free particle moving in a straight line with constant velocity has constant angular
      momentum about any fixed origin, even one that does not lie on its line of motion.
    answer: {value: true}
    explanation: |-
      True. $\frac{d\vec{L}}{dt}=\vec{v}\times m\vec{v}+\vec{r}\times\vec{F}=0+0$ because the
      force is zero. Geometrically $|\vec{L}|=mvd$, where $d$ is the perpendicular distance
      from the origin to the line, which does not change, and the direction of $\vec{L}$ is
      fixed (normal to the plane containing O and the line).
    topic: classical-mechanics/particle/angular-momentum
    bloom: understand
    difficulty: 2
    tags: [angular-momentum, free-particle]

  - id: cm-am-05
    type: multiple_choice
    stem: |-
      A particle moves under a central force $\vec{F}=f(r)\,\hat{r}$ directed along the line
      to a fixed centre O. Which statements are true? Select all that apply.
    options:
      - text: The torque of the force about O is zero.
        correct: true
        fraction: 34
      - text: The angular momentum about O is conserved.
        correct: true
        fraction: 33
      - text: The motion takes place in a fixed plane through O.
        correct: true
        fraction: 33
      - text: The linear momentum of the particle is conserved.
        fraction: -50
      - text: The speed of the particle is constant.
        fraction: -50
    explanation: |-
      $\vec{\tau}=\vec{r}\times f(r)\hat{r}=0$ since $\vec{r}\parallel\hat{r}$, so $d\vec{L}/dt=0$:
      $\vec{L}$ is constant. Because $\vec{r}\perp\vec{L}$ at all times and $\vec{L}$ has a fixed
      direction, the orbit lies in the fixed plane through O normal to $\vec{L}$. The force is
      not zero, so $\vec{p}$ is **not** conserved, and in general the speed changes (e.g. a
      planet moves fastest at perihelion).
    topic: classical-mechanics/particle/angular-momentum
    bloom: analyze
    difficulty: 3
    tags: [central-force, angular-momentum, conservation]

  # ---------------------------------------------------------------- work-energy theorem
  - id: cm-we-01
    type: numeric
    stem: |-
      The speed of a $3.0\ \mathrm{kg}$ block increases from $2.0\ \mathrm{m/s}$ to
      $6.0\ \mathrm{m/s}$. How much work is done on it by the net force?
    answer: {value: 48.0, tolerance_rel: 0.01, unit: J, sig_figs: 2}
    explanation: |-
      By the work-energy theorem $W_{12}=T_2-T_1$:
      $$W_{12}=\frac{1}{2}m\left(v_2^2-v_1^2\right)=\frac{1}{2}(3.0)(36-4.0)=48\ \mathrm{J}.$$
    topic: classical-mechanics/particle/work-energy
    bloom: apply
    difficulty: 1
    tags: [work-energy-theorem, kinetic-energy]

  - id: cm-we-02
    type: numeric
    stem: |-
      A particle of mass $5.0\ \mathrm{kg}$, initially at rest at the origin, is acted on by
      the constant net force $\vec{F}=(3.0\,\hat{i}+4.0\,\hat{j})\ \mathrm{N}$ and moves to the
      point $(2.0, 1.0, 0)\ \mathrm{m}$. What is its speed there?
    answer: {value: 2.0, tolerance_rel: 0.01, unit: m/s, sig_figs: 2}
    explanation: |-
      For a constant force, $W_{12}=\int_1^2\vec{F}\cdot d\vec{r}=\vec{F}\cdot\Delta\vec{r}=3.0\times 2.0+4.0\times 1.0=10\ \mathrm{J}$.
      The work-energy theorem gives $\frac{1}{2}mv^2=W_{12}$, so
      $$v=\sqrt{\frac{2W_{12}}{m}}=\sqrt{\frac{2\times 10}{5.0}}=2.0\ \mathrm{m/s}.$$
    topic: classical-mechanics/particle/work-energy
    bloom: apply
    difficulty: 2
    tags: [work-energy-theorem, dot-product]

  - id: cm-we-03
    type: single_choice
    stem: 'The work-energy theorem $W_{12}=T_2-T_1$, where $W_{12}$ is the work done on a particle by the net force, holds ____.'
    options:
      - text: for every kind of force, conservative or not
        correct: true
      - text: only for conservative forces
        misconception: wet-needs-conservative
      - text: only when no friction acts
      - text: only for constant forces
    explanation: |-
      The derivation uses nothing but Newton's second law:
      $\vec{F}\cdot d\vec{r}=m\frac{d\vec{v}}{dt}\cdot\vec{v}\,dt=\frac{d}{dt}\left(\frac{1}{2}mv^2\right)dt$,
      so $W_{12}=\int_1^2\vec{F}\cdot d\vec{r}=T_2-T_1$ for **any** net force. Note that
      $W_{12}$ is the work done **on** the particle (by the force); the work done *by* the
      particle would have the opposite sign. Conservative forces are needed only
      for the further step $W_{12}=V_1-V_2$, which leads to conservation of $T+V$.
    topic: classical-mechanics/particle/work-energy
    bloom: understand
    difficulty: 2
    tags: [work-energy-theorem, seed-fix]

  - id: cm-we-04
    type: true_false
    stem: The normal force exerted by a fixed, smooth inclined plane on a block sliding down it does no work on the block.
    answer: {value: true}
    explanation: |-
      True. The normal force is perpendicular to the surface and the displacement of the
      block is along the surface, so $\vec{N}\cdot d\vec{r}=0$. By the work-energy theorem,
      only gravity changes the block's kinetic energy:
      $\Delta T=mg\,\Delta h$. (If the incline itself moved, the normal force could do work.)
    topic: classical-mechanics/particle/work-energy
    bloom: understand
    difficulty: 1
    tags: [normal-force, work]

  # ---------------------------------------------------------------- conservative forces
  - id: cm-cf-01
    type: multiple_choice
    stem: |-
      For a force field $\vec{F}(\vec{r})$ defined in all of space, which statements are each
      equivalent to "$\vec{F}$ is conservative"? Select all that apply.
    options:
      - text: The work done by $\vec{F}$ between two points is the same for every path joining them.
        correct: true
        fraction: 34
      - text: '$\nabla\times\vec{F}=0$ everywhere.'
        correct: true
        fraction: 33
      - text: '$\vec{F}=-\nabla V$ for some scalar function $V(\vec{r})$.'
        correct: true
        fraction: 33
      - text: '$\vec{F}$ is always perpendicular to the velocity of the particle.'
        fraction: -50
      - text: The magnitude of $\vec{F}$ is the same everywhere.
        fraction: -50
    explanation: |-
      Path independence, $\oint\vec{F}\cdot d\vec{r}=0$, zero curl (in a simply connected
      region such as all of space) and the existence of a potential with $\vec{F}=-\nabla V$
      are equivalent (Stokes' theorem links the first two; $V(\vec{r})=-\int_{\vec{r}_0}^{\vec{r}}\vec{F}\cdot d\vec{r}$
      constructs the potential). A force perpendicular to the velocity does no work but need
      not be a function of position at all (e.g. the magnetic force), and a force of constant
      magnitude can be non-conservative (e.g. friction).
    topic: classical-mechanics/particle/conservative-forces
    bloom: understand
    difficulty: 3
    tags: [conservative-force, curl, potential]

  - id: cm-cf-02
    type: numeric
    stem: |-
      A particle moves along the $x$-axis in the potential energy
      $V(x)=3x^2-2x^3$, with $V$ in joules and $x$ in metres. What is the force on the
      particle (the $x$-component, with sign) at $x=2.0\ \mathrm{m}$?
    answer: {value: 12.0, tolerance_rel: 0.01, unit: N, sig_figs: 2}
    explanation: |-
      In one dimension $\vec{F}=-\nabla V$ becomes $F=-\frac{dV}{dx}=-(6x-6x^2)$. At
      $x=2.0\ \mathrm{m}$: $F=-(12-24)=+12\ \mathrm{N}$, i.e. the force points in the $+x$
      direction, downhill on the potential curve.
    topic: classical-mechanics/particle/conservative-forces
    bloom: apply
    difficulty: 2
    tags: [potential-energy, gradient, one-dimension]

  - id: cm-cf-03
    type: short_answer
    stem: What is the curl, $\nabla\times\vec{F}$, of a conservative force field? (one word or number)
    answer:
      accepted: [zero, '0', the zero vector, zero vector, null vector]
      case_sensitive: false
    explanation: |-
      **Zero.** If $\vec{F}=-\nabla V$ then $\nabla\times\vec{F}=-\nabla\times\nabla V=0$, because the
      curl of any gradient vanishes (mixed partial derivatives commute).
    topic: classical-mechanics/particle/conservative-forces
    bloom: remember
    difficulty: 1
    tags: [curl, conservative-force]

  - id: cm-cf-04
    type: true_false
    stem: 'The force field $\vec{F}=(y\,\hat{i}+x\,\hat{j})$ (in newtons, with $x$, $y$ in metres) is conservative.'
    answer: {value: true}
    explanation: |-
      True. $\nabla\times\vec{F}=\left(\frac{\partial F_y}{\partial x}-\frac{\partial F_x}{\partial y}\right)\hat{k}=(1-1)\hat{k}=0$,
      and indeed $\vec{F}=-\nabla V$ with $V=-xy$: $-\partial V/\partial x=y$, $-\partial V/\partial y=x$.
    topic: classical-mechanics/particle/conservative-forces
    bloom: apply
    difficulty: 2
    tags: [curl, potential]

  - id: cm-cf-05
    type: single_choice
    stem: Which of these forces is non-conservative?
    options:
      - text: kinetic (sliding) friction
        correct: true
      - text: the uniform gravitational force near the Earth's surface
      - text: the restoring force of an ideal spring, $F=-kx$
      - text: the electrostatic force between two fixed point charges
    explanation: |-
      Sliding friction always opposes the motion, so the work it does over a path is
      $-\mu N\times(\text{path length})$, which depends on the path: it is non-conservative.
      Uniform gravity ($V=mgh$), the spring ($V=\frac{1}{2}kx^2$) and the Coulomb force
      ($V\propto 1/r$) all derive from potentials.
    topic: classical-mechanics/particle/conservative-forces
    bloom: understand
    difficulty: 1
    tags: [friction, conservative-force]

  # ---------------------------------------------------------------- energy conservation
  - id: cm-ec-01
    type: numeric
    stem: |-
      A stone is dropped from rest from a height of $20\ \mathrm{m}$. Neglecting air
      resistance and taking $g=9.81\ \mathrm{m/s^2}$, with what speed does it reach the ground?
    answer: {value: 19.81, tolerance_rel: 0.01, unit: m/s, sig_figs: 3}
    explanation: |-
      Gravity is conservative, so $T_1+V_1=T_2+V_2$:
      $0+mgh=\frac{1}{2}mv^2+0$, giving
      $$v=\sqrt{2gh}=\sqrt{2\times 9.81\times 20}=19.8\ \mathrm{m/s}.$$
      The mass cancels.
    topic: classical-mechanics/particle/energy-conservation
    bloom: apply
    difficulty: 1
    tags: [free-fall, energy-conservation]

  - id: cm-ec-02
    type: numeric
    stem: |-
      A block of mass $0.60\ \mathrm{kg}$ on a smooth horizontal surface is pushed against a
      spring of force constant $250\ \mathrm{N/m}$, compressing it by $0.12\ \mathrm{m}$, and
      released from rest. What is the speed of the block when it leaves the spring?
    answer: {value: 2.449, tolerance_rel: 0.01, unit: m/s, sig_figs: 3}
    explanation: |-
      With $V=\frac{1}{2}kx^2$, conservation of $T+V$ gives $\frac{1}{2}kx^2=\frac{1}{2}mv^2$:
      $$v=x\sqrt{\frac{k}{m}}=0.12\sqrt{\frac{250}{0.60}}=0.12\times 20.41=2.45\ \mathrm{m/s}.$$
    topic: classical-mechanics/particle/energy-conservation
    bloom: apply
    difficulty: 2
    tags: [spring, energy-conservation]

  - id: cm-ec-03
    type: single_choice
    stem: 'From $W_{12}=T_2-T_1$ and $W_{12}=V_1-V_2$ the chapter concludes $T_1+V_1=T_2+V_2$. Which assumption makes the second relation valid?'
    options:
      - text: The force is derivable from a potential, $\vec{F}=-\nabla V(\vec{r})$, with no explicit time dependence.
        correct: true
      - text: The mass of the particle is constant.
      - text: The force is constant in magnitude and direction.
      - text: The particle moves in a straight line.
    explanation: |-
      $W_{12}=\int_1^2\vec{F}\cdot d\vec{r}=-\int_1^2\nabla V\cdot d\vec{r}=-\int_1^2 dV=V_1-V_2$
      requires $\vec{F}=-\nabla V$ with $V=V(\vec{r})$ only (if $V$ depended explicitly on $t$,
      $\nabla V\cdot d\vec{r}$ would not be the total change $dV$). Note that $V_1-V_2$ is the
      **decrease** of potential energy. Then $T_2-T_1=V_1-V_2$, i.e. $T+V$ is constant.
    topic: classical-mechanics/particle/energy-conservation
    bloom: understand
    difficulty: 3
    tags: [energy-conservation, potential, seed-fix]

  - id: cm-ec-04
    type: numeric
    stem: |-
      A simple pendulum of length $1.0\ \mathrm{m}$ is released from rest with the string at
      $60^\circ$ to the vertical. Taking $g=9.81\ \mathrm{m/s^2}$, what is the speed of the bob
      at the lowest point?
    answer: {value: 3.132, tolerance_rel: 0.01, unit: m/s, sig_figs: 3}
    explanation: |-
      The tension is always perpendicular to the velocity and does no work; gravity is
      conservative with $V=mgl(1-\cos\theta)$. So
      $\frac{1}{2}mv^2=mgl(1-\cos 60^\circ)$ and
      $$v=\sqrt{2gl(1-\cos 60^\circ)}=\sqrt{2\times 9.81\times 1.0\times 0.5}=3.13\ \mathrm{m/s}.$$
    topic: classical-mechanics/particle/energy-conservation
    bloom: apply
    difficulty: 2
    tags: [pendulum, energy-conservation]
