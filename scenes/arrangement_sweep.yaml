# Arrangements of the pair: the second filament's midpoint moved along the flow (D, the
# separation of the midpoints: 0.3 as in the paper, 0.4, 0.6) and across it (offset 0, 0.02,
# 0.05 above the centre line; F1 stays on it), over the paper's 3 L x 3 G at Kb = 0.01.
# An offset shared symmetrically about the centre line would keep the half-turn symmetry that
# makes F1 and F2 identical (docs/scenes.md); moving F2 alone breaks it, through the walls.
#   python -m tibm sweep scenes/arrangement_sweep.yaml --tier quick --workers 2
name: arrangement
base: paper_cshape.yaml
grid:
  filaments.1.center: [[1.15, 0.25], [1.15, 0.27], [1.15, 0.30],
                       [1.25, 0.25], [1.25, 0.27], [1.25, 0.30],
                       [1.45, 0.25], [1.45, 0.27], [1.45, 0.30]]
  filaments.*.length: [0.1, 0.2, 0.3]
  flow.shear_rate: [8, 16, 32]
  filaments.*.bending: [0.01]
tiers:
  quick: {domain.nx: 256, domain.ny: 64, time.dt: 4.0e-4, output.interval: 0.01,
          output.field_interval: 0, render: off}
  full: {domain.nx: 512, domain.ny: 128, time.dt: 1.0e-4, output.interval: 0.01,
         output.field_interval: 0, render: off}
tier: quick
