"""The models: a uniform rod, two links and a chain of n links striking the granular bed.

* :mod:`granlib.models.forces` -- the resistance of the bed, the paper's Eq. (1)-(4), the one
  physics the models share;
* :mod:`granlib.models.rft` -- a second resistance law, resistive force theory distributed over
  the immersed part of the last link, which the chain's fixed-step loop runs for any n
  (``simulate_chain(..., law=RFTLaw(...))``);
* :mod:`granlib.models.single` -- the single pendulum (its methods ``events``, the exact
  solution, and ``euler``, the paper's);
* :mod:`granlib.models.double` -- the double pendulum (``events``, ``heun``, the paper's, and
  ``rk4``), with its closed-form 2 x 2 terms;
* :mod:`granlib.models.chain` -- a chain of 1 ... 6 links on the generated terms of
  :mod:`granlib.models.dynamics`, pinned at O with every method, or with a free base
  (``base="free"``, Marghitu & Lee's free link) with the fixed-step ones;
* :mod:`granlib.models.kernels`, :mod:`granlib.models.dynamics`,
  :mod:`granlib.models.fixed_step` -- the generated functions and the force law compiled, a
  chain's terms for each n, and the chain's fixed-step loop.

Every model answers with the records of :mod:`granlib.solvers.integrators` and runs on the
methods of :mod:`granlib.solvers` or on its own fixed-step loop; a model imports
:mod:`granlib.params`, the symbolic layer and the methods, never a study or a chapter.

Written twice, on purpose: the double pendulum keeps its closed-form accelerations (Cramer's
rule on the generated 2 x 2 terms) and its own fixed-step loop on scalars, beside the chain's
generated n-link terms (a Cholesky solve) and the chain's loop on arrays
(:func:`granlib.models.fixed_step.runner`).  The chain of two links is the same model, and
:func:`granlib.models.chain.simulate_chain` answers the paper's three double-pendulum cases
with the same fixed-step stopping times, but not with the same numbers: the final states
differ in the last bits for every method, the exact stopping times by up to 1e-13 s, and the
chain is slower: 1.3 to 1.4 times with ``events``, 1.4 to 3.4 times with ``heun`` and ``rk4``
over the three cases in two runs (``python benchmarks/bench_chain.py --against-double``,
December 2026, this project's 2-core machine).  Putting the double pendulum on
the chain's terms or loop would therefore change the reproduced digits' last bits and slow
every double-pendulum study; a change to the force law or the stopping rule must be made in
both (``tests/test_chain.py`` checks that the two models agree).
"""
