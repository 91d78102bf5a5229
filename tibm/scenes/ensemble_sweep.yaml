# The ensemble of the default model's sensitive case: the one case whose class a screen of the
# study tier changes (L = 0.3, G = 32, Kb = 0.75: springy at dt = 6.25e-4, a c-shape at dt / 2,
# its peak turning 29.95 deg against the springy limit of 30), run from 9 pairs of initial angles,
# the unperturbed pair and 8 nudged by up to 1e-3 deg, as the study report's section "Sensitive
# outcomes" prints them (docs/sweeps.md). Member 0 is the paper sweep's run, with its case id.
#   python -m tibm sweep scenes/ensemble_sweep.yaml --tier study_rotlet --workers 2
#   python -m tibm study renders/sweep/paper-study_rotlet ... --ensemble renders/sweep/ensemble-study_rotlet
name: ensemble
base: paper_cshape.yaml
grid:
  filaments.*.length, flow.shear_rate, filaments.*.bending: [[0.3, 32, 0.75]]
  filaments.0.angle, filaments.1.angle: [[-5, -5], [-5.0009919, -4.9992556], [-5.0005145, -4.9996979], [-5.0000318, -4.9994229], [-4.9992386, -4.9992006], [-4.999958, -4.9990717], [-4.9991773, -4.9996445], [-4.9994782, -5.0006426], [-4.999263, -4.999001]]
tiers:
  # paper_sweep.yaml's tier of the default model (the filament with a cross-section)
  study_rotlet: {domain.nx: 512, domain.ny: 128, time.dt: 6.25e-4, output.interval: 0.01,
                 output.field_interval: 0, render: off}
tier: study_rotlet
