# The study tier's time-step screen where outcomes are most sensitive: paper_sweep.yaml's 48
# cases at G = 32 (3 L x 16 Kb; the same scenes and case ids as its tier study_dt2) at half the
# study tier's dt. A case whose class or tumble count changes is sensitive
# (python -m tibm study renders/sweep/paper-study --screen renders/sweep/screen-study_dt2,
# docs/sweeps.md "Sensitive outcomes and ensembles"). The whole 144 at dt / 2 is paper_sweep.yaml's
# tier study_dt2 (about 4 h of case time on this machine's 2 cores).
#   python -m tibm sweep scenes/screen_sweep.yaml --workers 2
name: screen
base: paper_cshape.yaml
grid:
  filaments.*.length: [0.1, 0.2, 0.3]
  flow.shear_rate: [32]
  filaments.*.bending: [1.0e-4, 2.5e-4, 5.0e-4, 1.0e-3, 2.5e-3, 5.0e-3, 7.5e-3, 0.01, 0.025, 0.05,
                        0.075, 0.1, 0.25, 0.5, 0.75, 1.0]
tiers:
  study_dt2: {domain.nx: 512, domain.ny: 128, time.dt: 3.125e-4, output.interval: 0.01,
              output.field_interval: 0, render: off}
tier: study_dt2
