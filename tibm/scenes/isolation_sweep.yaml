# The isolation baseline: the paper's 144 (L, G, Kb) cases (paper_sweep.yaml) with one filament
# alone in the same channel, on the same tiers. Against the paper sweep it measures what the
# neighbour changes (python -m tibm study SWEEP_DIR --alone ISOLATION_DIR).
#   python -m tibm sweep scenes/isolation_sweep.yaml --tier quick --workers 2
name: isolation
base: paper_single.yaml
grid:
  filaments.*.length: [0.1, 0.2, 0.3]
  flow.shear_rate: [8, 16, 32]
  filaments.*.bending: [1.0e-4, 2.5e-4, 5.0e-4, 1.0e-3, 2.5e-3, 5.0e-3, 7.5e-3, 0.01, 0.025, 0.05,
                        0.075, 0.1, 0.25, 0.5, 0.75, 1.0]
tiers:
  # the tiers quick, full and study run force-only points (ib.cross_section: none), the model their
  # committed runs in renders/sweep/ were made with; quick and full the 4-point kernel with 100
  # points, that set-up's; the base scene's own kernel is the Gaussian of docs/method.md
  quick: {ib.cross_section: none, domain.nx: 256, domain.ny: 64, time.dt: 2.0e-4, output.interval: 0.01,
          output.field_interval: 0, render: off,
          ib.delta: peskin4, ib.width: null, filaments.*.points: 100}
  full: {ib.cross_section: none, domain.nx: 512, domain.ny: 128, time.dt: 1.0e-4, output.interval: 0.01,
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
