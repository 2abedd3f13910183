"""``python -m jerimun.cli``: the ``jerimun`` command."""

from jerimun.cli import main

raise SystemExit(main())
