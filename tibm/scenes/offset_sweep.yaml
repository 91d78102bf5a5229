# The arrangements that split F1 and F2 on the quick tier, at the paper's grid: F2 moved 0.02 and
# 0.05 across the flow (F1 on the centre line), the midpoints D = 0.3 (the paper's) and 0.6 apart
# along the flow and centred on x = 1, over the paper's 3 L x 3 G at Kb = 0.01. A subset of
# arrangement_sweep.yaml (the same scenes), so that its full tier says whether the quick tier's
# F1 / F2 differences survive the finer grid and time step.
#   python -m tibm sweep scenes/offset_sweep.yaml --tier full --workers 2
#   python -m tibm study renders/sweep/offset-full
name: offset
base: paper_cshape.yaml
grid:
  filaments.0.center, filaments.1.center:
    - [[0.85, 0.25], [1.15, 0.27]]
    - [[0.85, 0.25], [1.15, 0.30]]
    - [[0.70, 0.25], [1.30, 0.27]]
    - [[0.70, 0.25], [1.30, 0.30]]
  filaments.*.length: [0.1, 0.2, 0.3]
  flow.shear_rate: [8, 16, 32]
  filaments.*.bending: [0.01]
tiers:
  # the tiers below run force-only points (ib.cross_section: none) and the 4-point kernel with 100
  # points, the set-up their committed runs were made
  # with (renders/sweep/); the base scene's own kernel is the Gaussian of docs/method.md
  # as arrangement_sweep.yaml's tiers
  quick: {ib.cross_section: none, domain.nx: 256, domain.ny: 64, time.dt: 2.0e-4, output.interval: 0.01,
          output.field_interval: 0, render: off,
          ib.delta: peskin4, ib.width: null, filaments.*.points: 100}
  full: {ib.cross_section: none, domain.nx: 512, domain.ny: 128, time.dt: 1.0e-4, output.interval: 0.01,
         output.field_interval: 0, render: off,
         ib.delta: peskin4, ib.width: null, filaments.*.points: 100}
  # the study tier on the default model (the filament with a cross-section, docs/method.md): its
  # cases are the arrangement sweep's of the same tier
  study_rotlet: {domain.nx: 512, domain.ny: 128, time.dt: 6.25e-4, output.interval: 0.01,
                 output.field_interval: 0, render: off}
tier: full
