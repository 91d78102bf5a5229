"""``python -m tibm ml DATASET.csv --out DIR`` and ``python -m tibm predict --length ...``.

Exit status 2, with one line naming the problem, for a dataset with missing columns, unknown
labels or too few samples per class, for a missing or unreadable model, and for inputs that are
not positive numbers.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

EXIT_BAD_INPUT = 2
DEFAULT_OUT = Path("renders/ml")
# the model of the committed study report: what predict uses until python -m tibm ml makes one
STUDY_MODEL = Path("renders/sweep/paper-quick/report/ml/model.joblib")


def ml_main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="python -m tibm ml", description="Train and evaluate the orbit-class classifiers.")
    p.add_argument("dataset", type=Path, help="a sweep's dataset.csv")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help=f"output folder (default {DEFAULT_OUT})")
    p.add_argument("--repeats", type=int, default=2, help="shuffles of the nested 10-fold CV (default 2)")
    p.add_argument("--jobs", type=int, default=-1, help="processes for the nested CV (default: every core)")
    p.add_argument("--min-per-class", type=int, default=2, help="fewest samples a class may have (default 2)")
    p.add_argument("--drop-rare", action="store_true", help="drop classes under --min-per-class instead of failing")
    args = p.parse_args(argv)
    from .data import DatasetError, load_dataset

    if args.repeats < 1:
        print(f"error: --repeats: got {args.repeats}; at least 1 is needed", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        datasets = load_dataset(args.dataset, args.min_per_class, args.drop_rare)
    except DatasetError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    from .report import run_ml

    results = run_ml(datasets, args.out, repeats=args.repeats, jobs=args.jobs)
    for f, m in results["saved_models"].items():
        knn = results["paper_protocol"][f]["rows"]["KNN"]
        print(f"[tibm ml] {f}: {results['samples'][f]} samples; paper protocol KNN ({knn['chosen']}) accuracy "
              f"{knn['accuracy']:.3f} [{knn['accuracy_low']:.2f}, {knn['accuracy_high']:.2f}]; best honest: "
              f"{m['model']} on {m['features']}, accuracy {m['cv_accuracy']:.3f}", file=sys.stderr)
    print(f"[tibm ml] {results['wall_s']:.1f} s -> {args.out}/table2.md, honest.md, accuracy.png, model.joblib",
          file=sys.stderr)
    from .interaction import arrangement_inputs, compare_inputs, comparison_markdown

    if arrangement_inputs(args.dataset):  # an arrangement sweep: does knowing the arrangement help?
        print("[tibm ml] the arrangement varies in this dataset: the honest protocol with and without it",
              file=sys.stderr)
        comparison = compare_inputs(args.dataset, repeats=args.repeats)
        (args.out / "arrangement.md").write_text(comparison_markdown(comparison))
        (args.out / "arrangement.json").write_text(json.dumps(comparison, indent=2) + "\n")
        for f, r in comparison.items():
            print(f"[tibm ml] {f}: honest accuracy {r['base']['accuracy']:.3f} on (L, Kb, G), {r['with']['accuracy']:.3f} "
                  f"with {', '.join(r['inputs'])} (McNemar p = {r['mcnemar']['p']:.3g}) -> {args.out}/arrangement.md",
                  file=sys.stderr)
    return 0


def _positive(name):
    def parse(text):
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"got {text!r}; a positive number is required") from None
        if not value > 0 or value == float("inf"):
            raise argparse.ArgumentTypeError(f"got {text!r}; a positive number is required")
        return value
    parse.__name__ = name
    return parse


def predict_main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="python -m tibm predict", description="Predict the orbit class of F1 and F2.")
    p.add_argument("--length", type=_positive("length"), required=True, help="L")
    p.add_argument("--bending", type=_positive("bending"), required=True, help="Kb")
    p.add_argument("--shear-rate", type=_positive("shear rate"), required=True, help="G")
    p.add_argument("--mu", type=_positive("mu"), default=10.0, help="viscosity (default 10)")
    p.add_argument("--model", type=Path,
                   help=f"saved model (default {DEFAULT_OUT}/model.joblib, written by python -m tibm ml, "
                        f"else the committed study's {STUDY_MODEL})")
    args = p.parse_args(argv)
    import joblib

    if args.model is None:
        args.model = DEFAULT_OUT / "model.joblib"
        if not args.model.exists() and STUDY_MODEL.exists():
            args.model = STUDY_MODEL

    try:
        saved = joblib.load(args.model)
        models = saved["models"]
    except FileNotFoundError:
        print(f"error: {args.model}: no such model; run python -m tibm ml DATASET.csv first", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as exc:  # noqa: BLE001 - any unpickling failure is the same problem to the user
        print(f"error: {args.model}: not a tibm model ({type(exc).__name__})", file=sys.stderr)
        return EXIT_BAD_INPUT
    from .data import make_features

    phi = args.mu * args.shear_rate * args.length**3 / args.bending
    print(f"L = {args.length:g}, Kb = {args.bending:g}, G = {args.shear_rate:g}, mu = {args.mu:g}: phi = {phi:.4g}")
    stands_for = saved.get("stands_for", {})  # one model for filaments with identical results
    for f, m in models.items():
        X = make_features(m["features"], args.length, args.bending, args.shear_rate, args.mu)
        proba = m["estimator"].predict_proba(X)[0]
        order = sorted(zip(m["classes"], proba), key=lambda cp: -cp[1])
        print(f"{' = '.join(stands_for.get(f, [f]))}: {order[0][0]}  (" + ", ".join(f"{c} {p:.2f}" for c, p in order if p > 0.005)
              + f"; {m['model']} on {m['features']})")
    return 0
