"""The symbolic layer: the models' equations derived once with sympy, and the code generated
from them.

* :mod:`granlib.symbolic.derivation` -- the position, velocity and Jacobian of the tip, the
  equations of motion of the single and double pendulum (the paper's Eq. 5-7) and of the
  n-link chain, by Lagrange's equations in generalized coordinates;
* :mod:`granlib.symbolic.codegen` -- those expressions written as plain Python functions
  (``python -m granlib.symbolic.codegen`` regenerates them; a test checks they are current);
* ``_generated`` and ``_generated_chain`` -- the generated modules themselves, which the
  compiled kernels (:mod:`granlib.models.kernels`, :mod:`granlib.models.dynamics`), the sketches
  and the energy audit import.

Nothing here imports the rest of granlib: the models, methods and studies import this layer,
never the other way round.
"""
