"""tibm.ml: predict a filament's orbit class from (L, Kb, G), as the paper does, and better.

    data.py      dataset.csv -> per-filament features and labels (checked)
    models.py    the five classifiers (Weka defaults), grids for nested CV, gradient boosting
    evaluate.py  pooled-CV metrics as the paper's Table 2, nested repeated CV, Wilson intervals
    report.py    Table 2, the honest table, Figs. 19-21, the saved model
    cli.py       python -m tibm ml DATASET.csv --out DIR; python -m tibm predict --length ...

scikit-learn, NumPy, SciPy, matplotlib; never imports Taichi.
"""
