# Jupyter Book 1 configuration (jupyter-book 1.0.4). Build with `make book`.
title: "granlib: a kinematic chain plunging into granular matter"
author: granlib contributors
copyright: "granlib contributors"
logo: ""

# The venv lives inside the book's root: build only what _toc.yml lists, and never look into
# the venv, the build folder or the test/benchmark trees.
only_build_toc_files: true
exclude_patterns:
  - .venv
  - _build
  - "**.ipynb_checkpoints"
  - .ci
  - .git
  - .pytest_cache
  - .ruff_cache
  - .hypothesis
  - "*.egg-info"
  - benchmarks
  - tests
  - granlib
  - README.md

execute:
  # `make book` executes the notebooks two at a time into this cache before the build
  # (book/execute.py: an entry is kept only while the notebook's code, granlib and the lock are
  # those it was executed with); the build then reads the executed notebooks from it.  A
  # notebook missing from the cache is executed by the build itself.
  execute_notebooks: cache
  cache: _build/.jupyter_cache
  timeout: 600
  allow_errors: false
  run_in_temp: false

parse:
  myst_enable_extensions:
    - dollarmath
    - amsmath
    - colon_fence

bibtex_bibfiles:
  - book/references.bib

# Nothing may be fetched from another host: no launch buttons, no Thebe, no repository or
# issue buttons, no analytics, no comments.
launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  jupyterhub_url: ""
  colab_url: ""
  deepnote_url: ""
  thebe: false

repository:
  url: ""
  branch: main

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_multitoc_numbering: false
  comments:
    hypothesis: false
    utterances: false
  extra_footer: ""
  # A favicon of the book's own: without one, Chromium asks the server for /favicon.ico and
  # every page logs a 404.
  favicon: book/_static/favicon.svg
  home_page_in_navbar: true

# The PDF (`make pdf`): Jupyter Book's LaTeX builder with sphinx-jupyterbook-latex (XeLaTeX,
# parts and chapters from _toc.yml, the code of cells folded in the HTML left out).
latex:
  latex_documents:
    targetname: granlib.tex

sphinx:
  local_extensions:
    granlib_book: book/_ext
  config:
    # The full extension list (it replaces Jupyter Book's default list rather than extending
    # it, as `extra_extensions` would): Jupyter Book's defaults minus sphinx_thebe, which is
    # disabled anyway and under Sphinx 7.4 emits its inline `const THEBE_JS_URL` script twice
    # (a JavaScript SyntaxError on every page); plus MathJax served locally
    # (sphinx-mathjax-offline; the module name has hyphens), citations and the API entries.
    extensions:
      - sphinx_togglebutton
      - sphinx_copybutton
      - myst_nb
      - jupyter_book
      - sphinx_comments
      - sphinx_external_toc
      - sphinx.ext.intersphinx
      - sphinx_design
      - sphinx_book_theme
      - sphinx-mathjax-offline
      - sphinxcontrib.bibtex
      - sphinx.ext.autodoc
      - sphinx.ext.napoleon
      - sphinx.ext.viewcode
      - granlib_book
    numfig: true
    # figures, tables and equations numbered through the book, 1, 2, ..., in the PDF as in the
    # HTML (not chapter.number)
    numfig_secnum_depth: 0
    math_numfig: true
    math_eqref_format: "({number})"
    bibtex_reference_style: author_year
    bibtex_default_style: plain
    autodoc_typehints: none
    autodoc_member_order: bysource
    napoleon_numpy_docstring: true
    napoleon_google_docstring: false
    napoleon_use_param: false  # keep "a, b : float" groups together
    # Markdown outputs of notebooks (display(Markdown(...))) parsed as MyST, not plain
    # CommonMark: their tables become <table>s and their $...$ becomes math.
    nb_render_markdown_format: myst
    nb_merge_streams: true
    nb_execution_show_tb: true
    html_show_sourcelink: false
    # pydata-sphinx-theme reads the colour mode from the template context; left unset it is
    # "", and every page logs "Got invalid theme mode". Light: the figures are drawn on white.
    html_context:
      default_mode: light
    # the book's own style sheet (book/_static/granlib.css): long signatures wrap and wide
    # tables scroll in their own box, so no page scrolls sideways on a phone
    # ... and plotly.js's cartesian bundle (npm, pinned in book/plotly/package-lock.json: `make
    # book` installs it), copied into _static by Sphinx at build time (the Explore chapter
    # loads it; no CDN)
    html_static_path: [book/_static,
                       book/plotly/node_modules/plotly.js-cartesian-dist-min/plotly-cartesian.min.js]
    # the primary sidebar: the theme's, then the indices (book/_templates/granlib-indices.html)
    templates_path: [book/_templates]
    html_sidebars:
      "**": [navbar-logo.html, icon-links.html, search-button-field.html, sbt-sidebar-nav.html,
             granlib-indices.html]
    html_css_files: [granlib.css]
    # the book's own script (book/_static/granlib.js): the sidebar toggles a reader sees open
    # and close the navigation (the themes bind only the hidden header copies); a number in a
    # table is never broken across lines
    html_js_files: [granlib.js]
    intersphinx_mapping: {}
    # The book's own extension (book/_ext/granlib_book.py): the citation from CITATION.cff.
    # API reference (book/api/): a reference to a granlib object that does not resolve fails
    # the build (-n -W); names of other projects cannot be resolved offline (no intersphinx
    # inventory may be fetched), so they alone are let through.
    nitpick_ignore_regex:
      - ["py:(class|exc|obj|data|func|meth|attr|mod)",
         "(numpy|np|scipy|sympy|sp|matplotlib|plt|argparse|collections|typing|pathlib|os|dataclasses|concurrent|multiprocessing|subprocess|signal|enum|math|numba|tqdm|IPython|io)(\\..*)?"]
      # a dotless lowercase target is a builtin (float, dict), a shape ("shape (n, m + 1)")
      # or prose in a type, never a granlib class (CamelCase, or dotted)
      - ["py:(class|exc|obj)", "[a-z_][\\w +\\-]*"]
      - ["py:(class|exc|obj)",
         "(None|Callable|Iterable|Iterator|Sequence|Mapping|ValueError|TypeError|RuntimeError|KeyError|OSError|Exception|KeyboardInterrupt|NamedTuple|Path|Figure|Axes|Animation|FuncAnimation|Expr|Symbol|Matrix|OdeSolution|OdeResult)"]
    # PDF: XeLaTeX's index with makeindex (Debian's xindy is a separate package the book does
    # not need); jupyterBook.cls loads bbm, which Debian ships only in texlive-fonts-extra
    # (1.4 GB): book/_latex/bbm.sty stands in for it.
    latex_use_xindy: false
    latex_additional_files: [book/_latex/bbm.sty]
    latex_show_urls: "no"
    latex_elements:
      papersize: a4paper
      pointsize: 10pt
      # Figures at the text's width. Code small; tables (as wide as the HTML column, where
      # they scroll if they must) in a small font with narrow gaps and columns no narrower
      # than a number of nine digits, so that none runs into the margin; a code name may
      # break after an underscore, and a paragraph with long unbreakable words stretches its
      # spaces instead of overflowing; in the index, a module's dotted name
      # (granlib.solvers.integrators.SimulationResult) may break after each dot.
      preamble: |
        \setkeys{Gin}{width=\linewidth}
        \fvset{fontsize=\small}
        \AtBeginEnvironment{tabulary}{\footnotesize\setlength{\tabcolsep}{3pt}}
        \AtBeginEnvironment{longtable}{\footnotesize\setlength{\tabcolsep}{3pt}}
        \setlength{\emergencystretch}{3em}
        \setlength{\tymin}{48pt}
        \let\granlibunderscore\textunderscore
        \DeclareRobustCommand{\_}{\granlibunderscore\ifmmode\else\penalty\exhyphenpenalty\hskip0pt\relax\fi}
        \AtBeginDocument{\pdfstringdefDisableCommands{\def\_{\textunderscore}}}
        \ExplSyntaxOn
        \cs_new_protected:Npn \granlib_dots_breakable:n #1
          {
            \tl_set:Nn \l_tmpa_tl {#1}
            \tl_replace_all:Nnn \l_tmpa_tl { . } { . \penalty \exhyphenpenalty \hskip 0pt \relax }
            \tl_use:N \l_tmpa_tl
          }
        \cs_set_eq:NN \granlibdotsbreakable \granlib_dots_breakable:n
        \ExplSyntaxOff
        \renewcommand{\sphinxstyleindexextra}[1]{ (\emph{\granlibdotsbreakable{#1}})}
