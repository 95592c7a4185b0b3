"""``python -m haac``: the haac command (haac.cli)."""

from haac.cli import main

raise SystemExit(main())
