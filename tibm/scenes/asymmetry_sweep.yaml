# Unequal filaments: F2 stiffer than F1 (Kb x 1, 2, 10) and turned a little further into the
# compressional quadrant (-5, -6 and -10 deg against F1's -5), on the paper's set-up (D = 0.3, both on
# the centre line) over its 3 L x 3 G at F1's Kb = 0.01. Either inequality breaks the half-turn
# symmetry that makes the paper's F1 and F2 identical (docs/sweeps.md).
#   python -m tibm sweep scenes/asymmetry_sweep.yaml --tier quick --workers 2
name: asymmetry
base: paper_cshape.yaml
grid:
  filaments.1.bending: [0.01, 0.02, 0.1]
  filaments.1.angle: [-5.0, -6.0, -10.0]
  filaments.*.length: [0.1, 0.2, 0.3]
  flow.shear_rate: [8, 16, 32]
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
tier: quick
