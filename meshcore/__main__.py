"""``python -m meshcore``: the ``leppmesh`` command."""

from .cli import main

raise SystemExit(main())
