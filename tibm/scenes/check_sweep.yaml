# The sweep tiers' time steps checked against a quarter of them: 24 cases of the paper sweep
# (3 L x 2 G x 4 Kb, phi = mu G L^3 / Kb from 1.6 to 86,400: every orbit class), each tier's
# grid at its dt and at dt / 4 (the same scheme), and the quick tier against the paper's grid.
#   python -m tibm sweep scenes/check_sweep.yaml --tier quick      (and quick_ref, quick_perturbed,
#                                                       full, full_ref, quick_dt4e-4,
#                                                       quick_dt4e-4_ref, quick_dt4e-4_perturbed,
#                                                       study_fine, study_ref, study_perturbed,
#                                                       study_rotlet_768, study_rotlet_fine)
#   python -m tibm bench --only agreement
name: check
base: paper_cshape.yaml
grid:
  filaments.*.length: [0.1, 0.2, 0.3]
  flow.shear_rate: [16, 32]
  filaments.*.bending: [1.0e-4, 1.0e-3, 0.01, 0.1]
tiers:
  # the tiers below run force-only points (ib.cross_section: none), and all but `width` the 4-point
  # kernel with 100 points, the set-up their committed
  # runs were made with (renders/sweep/); the base scene's own kernel is the Gaussian of docs/method.md
  # as paper_sweep.yaml's tiers
  quick: {ib.cross_section: none, domain.nx: 256, domain.ny: 64, time.dt: 2.0e-4, output.interval: 0.01,
          output.field_interval: 0, render: off,
          ib.delta: peskin4, ib.width: null, filaments.*.points: 100}
  full: {ib.cross_section: none, domain.nx: 512, domain.ny: 128, time.dt: 1.0e-4, output.interval: 0.01,
         output.field_interval: 0, render: off,
         ib.delta: peskin4, ib.width: null, filaments.*.points: 100}
  # the full tier with the base scene's filament of physical width (ib.delta: gaussian, width
  # 0.016: sigma = 1.02 cells of 512x128, points spaced by sigma)
  width: {ib.cross_section: none, domain.nx: 512, domain.ny: 128, time.dt: 1.0e-4, output.interval: 0.01,
          output.field_interval: 0, render: off}
  # each tier's grid at a quarter of its dt
  quick_ref: {ib.cross_section: none, domain.nx: 256, domain.ny: 64, time.dt: 5.0e-5, output.interval: 0.01,
              output.field_interval: 0, render: off,
              ib.delta: peskin4, ib.width: null, filaments.*.points: 100}
  full_ref: {ib.cross_section: none, domain.nx: 512, domain.ny: 128, time.dt: 2.5e-5, output.interval: 0.01,
             output.field_interval: 0, render: off,
             ib.delta: peskin4, ib.width: null, filaments.*.points: 100}
  # the quick tier with both initial angles 1e-4 deg further into the compressional quadrant: how
  # much a class or tumble count moves under a perturbation far below any discretisation error
  quick_perturbed: {ib.cross_section: none, domain.nx: 256, domain.ny: 64, time.dt: 2.0e-4, output.interval: 0.01,
                    output.field_interval: 0, render: off, filaments.*.angle: -5.0001,
                    ib.delta: peskin4, ib.width: null, filaments.*.points: 100}
  # the quick grid at twice the quick tier's dt, and at a quarter of that: one tumble count short
  quick_dt4e-4: {ib.cross_section: none, domain.nx: 256, domain.ny: 64, time.dt: 4.0e-4, output.interval: 0.01,
                 output.field_interval: 0, render: off,
                 ib.delta: peskin4, ib.width: null, filaments.*.points: 100}
  quick_dt4e-4_ref: {ib.cross_section: none, domain.nx: 256, domain.ny: 64, time.dt: 1.0e-4, output.interval: 0.01,
                     output.field_interval: 0, render: off,
                     ib.delta: peskin4, ib.width: null, filaments.*.points: 100}
  quick_dt4e-4_perturbed: {ib.cross_section: none, domain.nx: 256, domain.ny: 64, time.dt: 4.0e-4, output.interval: 0.01,
                           output.field_interval: 0, render: off, filaments.*.angle: -5.0001,
                           ib.delta: peskin4, ib.width: null, filaments.*.points: 100}
  # the study tier (paper_sweep.yaml's: the Gaussian filament 0.016 wide, points: auto, 512x128,
  # dt = 6.25e-4; its runs of these cases are those of renders/sweep/paper-study) checked against
  # a grid twice as fine at the same width and dt, against its own dt / 4, and under a 1e-3 deg
  # nudge of both initial angles (an outcome that changes under it is sensitive: an ensemble's)
  study_fine: {ib.cross_section: none, domain.nx: 1024, domain.ny: 256, time.dt: 6.25e-4, output.interval: 0.01,
               output.field_interval: 0, render: off}
  study_ref: {ib.cross_section: none, domain.nx: 512, domain.ny: 128, time.dt: 1.5625e-4, output.interval: 0.01,
              output.field_interval: 0, render: off}
  study_perturbed: {ib.cross_section: none, domain.nx: 512, domain.ny: 128, time.dt: 6.25e-4, output.interval: 0.01,
                    output.field_interval: 0, render: off, filaments.*.angle: -5.001}
  # the study tier on the default model (the filament with a cross-section; its 512x128 runs of these
  # cases are those of renders/sweep/paper-study_rotlet) on grids 1.5 and 2 times as fine at the same
  # width and dt: the three grids of the grid convergence index (docs/validation.md)
  study_rotlet_768: {domain.nx: 768, domain.ny: 192, time.dt: 6.25e-4, output.interval: 0.01,
                     output.field_interval: 0, render: off}
  study_rotlet_fine: {domain.nx: 1024, domain.ny: 256, time.dt: 6.25e-4, output.interval: 0.01,
                      output.field_interval: 0, render: off}
tier: full
