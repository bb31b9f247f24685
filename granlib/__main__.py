"""``python -m granlib``: see :mod:`granlib.cli`."""

from .cli import exit_process, main

exit_process(main())
