"""python -m tibm: see tibm.cli. A Ctrl-C that lands before the run's own handler is installed
(while Python and Taichi import) still exits 130, the interrupted status, not 1."""

try:
    from .cli import main

    raise SystemExit(main())
except KeyboardInterrupt:
    raise SystemExit(130) from None
