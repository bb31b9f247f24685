"""The studies: what the book asks of the models, case after case.

* :mod:`granlib.studies.cases` -- one case from flat inputs (what the command line, the sweeps
  and the studies share), its summary and the version of the model code;
* :mod:`granlib.studies.sweep` -- grids of cases on every core or a cluster, written as one CSV
  file atomically, resumable;
* :mod:`granlib.studies.energy`, :mod:`granlib.studies.sensitivity`,
  :mod:`granlib.studies.uncertainty`, :mod:`granlib.studies.thresholds` -- the energy audit
  per resistance term, one-at-a-time sensitivity, Sobol indices and Monte Carlo, critical
  speeds;
* :mod:`granlib.studies.interpretations` -- the readings of the paper's omitted code, and the
  Runge-Kutta tableaux tried against its double-pendulum digits;
* :mod:`granlib.studies.chain_study` -- the longer chains;
* :mod:`granlib.studies.laws` -- the paper's pendulums under the point law and the distributed
  law (RFT), its calibrations and what the point force leaves out;
* :mod:`granlib.studies.dem` -- the fits of a 2-D discrete-element (LAMMPS) rod in a bed of
  discs, set beside the paper's law and resistive force theory;
* :mod:`granlib.studies.free_link` -- a free link dropped into the bed under both laws, over
  plausible ranges of the unknowns, beside the one experiment's nine measured stopping times.

A study imports the models, the methods, the symbolic layer, :mod:`granlib.runtime` and the
foundation (:mod:`granlib.params`, :mod:`granlib.reference`); never the book's helpers.
"""
