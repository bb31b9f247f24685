"""The book's helpers: what a chapter needs beyond the numbers.

* :mod:`granlib.chapters.chapter_params` -- every re-runnable chapter's parameters (the one
  schema: their names, types, defaults, ranges, units) and their check;
* :mod:`granlib.chapters.plotting`, :mod:`granlib.chapters.prose` -- figures, tables, the data
  files behind them, and the sentences composed from results;
* :mod:`granlib.chapters.equations` -- the derived expressions as the model chapters display
  them (simplified, short names, broken over lines for a narrow screen);
* :mod:`granlib.chapters.sketch`, :mod:`granlib.chapters.animation`,
  :mod:`granlib.chapters.explore` -- the mechanism's sketches, the animations, and the Explore
  chapter's grids and generated JavaScript;
* :mod:`granlib.chapters.tables` -- the chapters' tables, their rows built from a study's
  results;
* :mod:`granlib.chapters.law_figures`, :mod:`granlib.chapters.study_figures` -- the figures of
  the chapter on the two resistance laws, and of the chapters on longer chains, uncertainty,
  sweeps and rest;
* :mod:`granlib.chapters.runs` -- the study chapters' runs as those chapters call them (a
  grid with its rejected combinations set apart, an uncertainty study kept for the next
  execution);
* :mod:`granlib.chapters.rerun` -- a chapter executed with new parameters and rendered as a
  page (``python -m granlib rerun``).

This is the top layer: it imports the studies, the models and the methods, and nothing below
imports it.
"""
