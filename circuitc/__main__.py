"""Allow ``python -m circuitc``."""

try:
    from circuitc.cli.main import main
except KeyboardInterrupt:  # Ctrl-C while starting: the same exit status as later on
    raise SystemExit(130) from None

raise SystemExit(main())
