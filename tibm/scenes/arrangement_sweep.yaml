# Arrangements of the pair: the midpoints D = 0.3 (the paper's), 0.4 and 0.6 apart along the
# flow, placed symmetrically about x = 1 (a grid line on every tier, so that the grid keeps the
# set-up's half-turn symmetry: F1 and F2 at different places against the grid would differ by
# their discretisation errors alone, docs/sweeps.md), and F2 moved across the flow by offset
# 0, 0.02, 0.05 (F1 stays on the centre line); over the paper's 3 L x 3 G at Kb = 0.01.
# An offset shared symmetrically about the centre line would keep the symmetry; moving F2 alone
# breaks it, through the walls.
#   python -m tibm sweep scenes/arrangement_sweep.yaml --tier quick --workers 2
name: arrangement
base: paper_cshape.yaml
grid:
  filaments.0.center, filaments.1.center:
    - [[0.85, 0.25], [1.15, 0.25]]
    - [[0.85, 0.25], [1.15, 0.27]]
    - [[0.85, 0.25], [1.15, 0.30]]
    - [[0.80, 0.25], [1.20, 0.25]]
    - [[0.80, 0.25], [1.20, 0.27]]
    - [[0.80, 0.25], [1.20, 0.30]]
    - [[0.70, 0.25], [1.30, 0.25]]
    - [[0.70, 0.25], [1.30, 0.27]]
    - [[0.70, 0.25], [1.30, 0.30]]
  filaments.*.length: [0.1, 0.2, 0.3]
  flow.shear_rate: [8, 16, 32]
  filaments.*.bending: [0.01]
tiers:
  # the tiers below run force-only points (ib.cross_section: none) and the 4-point kernel with 100
  # points, the set-up their committed runs were made
  # with (renders/sweep/); the base scene's own kernel is the Gaussian of docs/method.md
  # quick: the quick grid at dt = 2e-4, as the paper sweep's quick tier (24 of 24 classes and
  # 22 of 24 tumble counts as at dt / 4 on check_sweep.yaml's cases, docs/validation.md)
  quick: {ib.cross_section: none, domain.nx: 256, domain.ny: 64, time.dt: 2.0e-4, output.interval: 0.01,
          output.field_interval: 0, render: off,
          ib.delta: peskin4, ib.width: null, filaments.*.points: 100}
  full: {ib.cross_section: none, domain.nx: 512, domain.ny: 128, time.dt: 1.0e-4, output.interval: 0.01,
         output.field_interval: 0, render: off,
         ib.delta: peskin4, ib.width: null, filaments.*.points: 100}
  # the quick grid at twice the quick tier's dt (python -m tibm bench --only agreement compares them)
  quick_dt4e-4: {ib.cross_section: none, domain.nx: 256, domain.ny: 64, time.dt: 4.0e-4, output.interval: 0.01,
                 output.field_interval: 0, render: off,
                 ib.delta: peskin4, ib.width: null, filaments.*.points: 100}
  # the paper's grid with the paper scenes' filament (Gaussian, 0.016 wide, points: auto) at their
  # dt = 6.25e-4, as paper_sweep.yaml's tier study
  study: {ib.cross_section: none, domain.nx: 512, domain.ny: 128, time.dt: 6.25e-4, output.interval: 0.01,
          output.field_interval: 0, render: off}
  # the study tier on the default model: the filament with a cross-section (docs/method.md)
  study_rotlet: {domain.nx: 512, domain.ny: 128, time.dt: 6.25e-4, output.interval: 0.01,
                 output.field_interval: 0, render: off}
tier: quick
