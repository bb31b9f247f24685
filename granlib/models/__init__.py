"""The models: a uniform rod, two links and a chain of n links striking the granular bed.

* :mod:`granlib.models.forces` -- the resistance of the bed, the paper's Eq. (1)-(4), the one
  physics the models share;
* :mod:`granlib.models.single` -- the single pendulum (its methods ``events``, the exact
  solution, and ``euler``, the paper's);
* :mod:`granlib.models.double` -- the double pendulum (``events``, ``heun``, the paper's, and
  ``rk4``), with its closed-form 2 x 2 terms;
* :mod:`granlib.models.chain` -- a chain of 1 ... 6 links on the generated terms of
  :mod:`granlib.models.dynamics`, with every method;
* :mod:`granlib.models.kernels`, :mod:`granlib.models.dynamics`,
  :mod:`granlib.models.fixed_step` -- the generated functions and the force law compiled, a
  chain's terms for each n, and the chain's fixed-step loop.

Every model answers with the records of :mod:`granlib.solvers.integrators` and runs on the
methods of :mod:`granlib.solvers`; a model imports the symbolic layer and the methods, never a
study or a chapter.
"""
