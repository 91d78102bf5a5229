# The paper's parametric study: 3 lengths x 3 shear rates x 16 bending rigidities = 144
# two-filament cases, on the Fig. 2 set-up of paper_cshape.yaml.
#   python -m tibm sweep scenes/paper_sweep.yaml --tier quick --workers 2
name: paper
base: paper_cshape.yaml
grid:
  filaments.*.length: [0.1, 0.2, 0.3]
  flow.shear_rate: [8, 16, 32]
  filaments.*.bending: [1.0e-4, 2.5e-4, 5.0e-4, 1.0e-3, 2.5e-3, 5.0e-3, 7.5e-3, 0.01, 0.025, 0.05,
                        0.075, 0.1, 0.25, 0.5, 0.75, 1.0]
tiers:
  # the tiers quick ... study_dt2 run force-only points (ib.cross_section: none), the model their
  # committed runs in renders/sweep/ were made with; quick and full the 4-point kernel with 100
  # points, that set-up's; the base scene's own kernel is the Gaussian of docs/method.md
  # 256x64 (the grid the orbit-class rule was calibrated on, docs/analysis.md) at dt = 2e-4, the
  # larger of the two dt whose tumble counts were checked against dt / 4 (scenes/check_sweep.yaml)
  # that meets the criterion of docs/validation.md
  quick: {ib.cross_section: none, domain.nx: 256, domain.ny: 64, time.dt: 2.0e-4, output.interval: 0.01,
          output.field_interval: 0, render: off,
          ib.delta: peskin4, ib.width: null, filaments.*.points: 100}
  # the paper's grid, 512x128, at dt = 1e-4
  full: {ib.cross_section: none, domain.nx: 512, domain.ny: 128, time.dt: 1.0e-4, output.interval: 0.01,
         output.field_interval: 0, render: off,
         ib.delta: peskin4, ib.width: null, filaments.*.points: 100}
  # the paper's grid with the paper scenes' filament (Gaussian, 0.016 wide, points: auto) at their
  # dt = 6.25e-4, a time error under 1e-4 of L at t = 0.3 (docs/performance.md)
  study: {ib.cross_section: none, domain.nx: 512, domain.ny: 128, time.dt: 6.25e-4, output.interval: 0.01,
          output.field_interval: 0, render: off}
  # the study tier's two sensitivity screens: both initial angles 1e-3 deg further into the
  # compressional quadrant, and half its dt; a case whose class or tumble count changes under
  # either is sensitive: the study report (--screen) gives the grid of its ensemble (docs/sweeps.md)
  study_perturbed: {ib.cross_section: none, domain.nx: 512, domain.ny: 128, time.dt: 6.25e-4, output.interval: 0.01,
                    output.field_interval: 0, render: off, filaments.*.angle: -5.001}
  study_dt2: {ib.cross_section: none, domain.nx: 512, domain.ny: 128, time.dt: 3.125e-4, output.interval: 0.01,
              output.field_interval: 0, render: off}
  # the study tier on the default model: the filament with a cross-section (docs/method.md)
  study_rotlet: {domain.nx: 512, domain.ny: 128, time.dt: 6.25e-4, output.interval: 0.01,
                 output.field_interval: 0, render: off}
  # its two sensitivity screens, as study_perturbed and study_dt2
  study_rotlet_perturbed: {domain.nx: 512, domain.ny: 128, time.dt: 6.25e-4, output.interval: 0.01,
                           output.field_interval: 0, render: off, filaments.*.angle: -5.001}
  study_rotlet_dt2: {domain.nx: 512, domain.ny: 128, time.dt: 3.125e-4, output.interval: 0.01,
                     output.field_interval: 0, render: off}
tier: quick
