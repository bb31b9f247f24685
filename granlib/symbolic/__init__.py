"""The symbolic layer: the models' equations derived once with sympy, and the code generated
from them.

* :mod:`granlib.symbolic.derivation` -- the position, velocity and Jacobian of the tip, the
  equations of motion of the single and double pendulum as the paper writes them (Eq. 5-7,
  Newton-Euler) and of the n-link chain, pinned at O or with a free base, by Lagrange's
  equations in generalized coordinates;
* :mod:`granlib.symbolic.distributed` -- the distributed resistance (resistive force theory)
  along the immersed part of the last link, and the rules that calibrate it;
* :mod:`granlib.symbolic.codegen` -- those expressions written as plain Python functions
  (``python -m granlib.symbolic.codegen``, ``make codegen``, regenerates them; tests check they
  are current);
* ``_generated``, ``_generated_chain``, ``_generated_free`` and ``_generated_rft`` -- the
  generated modules (the two pendulums; the pinned chain and the free-base chain for n = 1 ...
  6; the distributed law), which the models (:mod:`granlib.models.kernels`,
  :mod:`granlib.models.double`, :mod:`granlib.models.dynamics`, :mod:`granlib.models.rft`),
  the energy audit, the readings of the omitted code and the sketches import.

Nothing here imports the rest of granlib: the models, the studies and the book's helpers
import this layer, never the other way round.
"""
