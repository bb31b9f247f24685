"""The methods: how an equation of motion is integrated, whatever the model.

* :mod:`granlib.solvers.integrators` -- the result records and status messages every model
  returns, Euler's and RK4's steps, the guards around a solver, the scans for a crossing that
  one step of a solver missed;
* :mod:`granlib.solvers.dopri` -- a compiled DOP853 with dense output and event location,
  scipy's method step for step;
* :mod:`granlib.solvers.events` -- the exact, event-driven method: the regimes of the tip in
  the bed (free, sliding, stuck), the switches between them and the mixed linear
  complementarity problem (MLCP) that chooses the next one, for any model that describes itself
  as a :class:`~granlib.solvers.events.RegimeModel`;
* :mod:`granlib.solvers.compile_cache` -- ``jit``, numba's disk cache for compiled code,
  keyed alike in every process.

No module here imports a model, a study or the book's helpers; the models (single, double,
chain) plug their terms into these methods.  The chain's fixed-step loop (Euler, Heun, RK4 on
n links, either law, either base) is compiled on its generated terms and so lives with the
models, in :mod:`granlib.models.fixed_step`, as do the double pendulum's fused Heun and RK4
steps.
"""
