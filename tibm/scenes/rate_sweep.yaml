# The full study's rate on a sample: 12 cases of the paper sweep's full tier
# (2 L x 2 G x 3 Kb, the extremes and the middle; the same case ids as paper_sweep.yaml),
# run as one sweep into an empty folder on two workers; 144 / 12 times its wall time is the
# whole study's, less the tail (docs/performance.md).
#   python -m tibm sweep scenes/rate_sweep.yaml --workers 2
name: rate
base: paper_cshape.yaml
grid:
  filaments.*.length: [0.1, 0.3]
  flow.shear_rate: [8, 32]
  filaments.*.bending: [1.0e-4, 0.01, 1.0]
tiers:
  # the tiers below run force-only points (ib.cross_section: none) and the 4-point kernel with 100
  # points, the set-up their committed runs were made
  # with (renders/sweep/); the base scene's own kernel is the Gaussian of docs/method.md
  # as paper_sweep.yaml's full tier
  full: {ib.cross_section: none, domain.nx: 512, domain.ny: 128, time.dt: 1.0e-4, output.interval: 0.01,
         output.field_interval: 0, render: off,
         ib.delta: peskin4, ib.width: null, filaments.*.points: 100}
tier: full
