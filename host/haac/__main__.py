from haac.cli import main

raise SystemExit(main())
