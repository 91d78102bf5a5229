"""``python -m tibm ml DATASET.csv --out DIR`` and ``python -m tibm predict --length ...``.

Exit status 2, with one line naming the problem, for a dataset with missing columns, unknown
labels or too few samples per class, for a missing or unreadable model, and for inputs that are
not positive numbers.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from .models import HONEST_MODELS

EXIT_BAD_INPUT = 2
DEFAULT_OUT = Path("renders/ml")
# the model of the committed study report on the default model
# (renders/sweep/paper-study_rotlet/report/ml/model.joblib),
# shipped in the package: what predict uses until python -m tibm ml makes one
STUDY_MODEL = Path(__file__).resolve().parents[1] / "data" / "paper_study_model.joblib"


def ml_main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="python -m tibm ml", description="Train and evaluate the orbit-class classifiers.")
    p.add_argument("dataset", type=Path, help="a sweep's dataset.csv")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help=f"output folder (default {DEFAULT_OUT})")
    p.add_argument("--repeats", type=int, default=2, help="shuffles of the nested 10-fold CV (default 2)")
    p.add_argument("--jobs", type=int, default=-1, help="processes for the nested CV (default: every core)")
    p.add_argument("--min-per-class", type=int, default=2, help="fewest samples a class may have (default 2)")
    p.add_argument("--drop-rare", action="store_true", help="drop classes under --min-per-class instead of failing")
    p.add_argument("--models", default=",".join(HONEST_MODELS),
                   help=f"the honest protocol's models, comma-separated (default {','.join(HONEST_MODELS)}; "
                        "ANN and GB are the slow ones)")
    args = p.parse_args(argv)
    from .data import DatasetError, load_dataset

    if args.repeats < 1:
        print(f"error: --repeats: got {args.repeats}; at least 1 is needed", file=sys.stderr)
        return EXIT_BAD_INPUT
    models = tuple(m.strip() for m in args.models.split(",") if m.strip())
    unknown = [m for m in models if m not in HONEST_MODELS]
    if unknown or not models:
        print(f"error: --models: got {args.models!r}; allowed: a comma-separated choice of {', '.join(HONEST_MODELS)}",
              file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        datasets = load_dataset(args.dataset, args.min_per_class, args.drop_rare)
    except DatasetError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    from .report import run_ml

    results = run_ml(datasets, args.out, repeats=args.repeats, jobs=args.jobs, models=models)
    for f, m in results["saved_models"].items():
        knn = results["paper_protocol"][f]["rows"]["KNN"]
        print(f"[tibm ml] {f}: {results['samples'][f]} samples; paper protocol KNN ({knn['chosen']}) accuracy "
              f"{knn['accuracy']:.3f} [{knn['accuracy_low']:.2f}, {knn['accuracy_high']:.2f}]; best honest: "
              f"{m['model']} on {m['features']}, accuracy {m['cv_accuracy']:.3f}", file=sys.stderr)
    print(f"[tibm ml] {results['wall_s']:.1f} s -> {args.out}/table2.md, honest.md, accuracy.png, model.joblib",
          file=sys.stderr)
    from .interaction import MODEL_FILE, arrangement_inputs, compare_inputs, comparison_json, comparison_markdown, save_models

    if arrangement_inputs(args.dataset):  # an arrangement sweep: does knowing the arrangement help?
        print("[tibm ml] the arrangement varies in this dataset: the honest protocol with and without it",
              file=sys.stderr)
        comparison = compare_inputs(args.dataset, repeats=args.repeats, models=models)
        (args.out / "arrangement.md").write_text(comparison_markdown(comparison))
        (args.out / "arrangement.json").write_text(comparison_json(comparison))
        save_models(comparison, args.out / MODEL_FILE)
        for f, r in comparison.items():
            print(f"[tibm ml] {f}: honest accuracy {r['base']['accuracy']:.3f} on (L, Kb, G), {r['with']['accuracy']:.3f} "
                  f"with {', '.join(r['inputs'])} (McNemar p = {r['mcnemar']['p']:.3g}) -> {args.out}/arrangement.md",
                  file=sys.stderr)
        print(f"[tibm ml] models on the arrangement inputs -> {args.out}/{MODEL_FILE} (predict --model)", file=sys.stderr)
    return 0


def _number(name, positive: bool):
    def parse(text):
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not math.isfinite(value) or (positive and not value > 0):
            raise argparse.ArgumentTypeError(f"got {text!r}; a {'positive' if positive else 'finite'} number is required")
        return value
    parse.__name__ = name
    return parse


# the paper's arrangement, which a model trained on (L, Kb, G) alone assumes
PAPER_ARRANGEMENT = {"separation": 0.3, "offset": 0.0, "angle": -5.0}
# the option that sets each dataset column of a filament's row (F2 sees the pair from its side)
_PAIR_OPTIONS = {"D": "--separation", "offset": "--offset"}
OPTION_OF = {"F1": {"L": "--length", "Kb": "--bending", "angle": "--angle", "L_other": "--f2-length",
                    "Kb_other": "--f2-bending", "angle_other": "--f2-angle", **_PAIR_OPTIONS},
             "F2": {"L": "--f2-length", "Kb": "--f2-bending", "angle": "--f2-angle", "L_other": "--length",
                    "Kb_other": "--bending", "angle_other": "--angle", **_PAIR_OPTIONS}}


def pair_inputs(args) -> dict[str, dict[str, float]]:
    """Each filament's row as dataset.csv would hold it (tibm.sweep.records.arrangement): its own L, Kb and
    angle, G, and the other midpoint less its own (D, offset) with the other's L, Kb and angle."""
    one = {"L": args.length, "Kb": args.bending, "angle": args.angle}
    two = {"L": args.f2_length or args.length, "Kb": args.f2_bending or args.bending,
           "angle": args.angle if args.f2_angle is None else args.f2_angle}
    rows = {}
    for name, me, other, sign in (("F1", one, two, 1.0), ("F2", two, one, -1.0)):
        rows[name] = {**me, "G": args.shear_rate, "D": sign * args.separation, "offset": sign * args.offset,
                      "L_other": other["L"], "Kb_other": other["Kb"], "angle_other": other["angle"]}
    return rows


def _arrangement_problem(model: dict, filament: str, row: dict, paper_row: dict, path: Path) -> str | None:
    """Why the model cannot be asked about this row's arrangement, or None. A model on
    (L, Kb, G) alone was trained on the paper's arrangement (``paper_row``: equal filaments)."""
    if "inputs" in model:
        fixed, trained = model["fixed"], None
    else:
        fixed = {c: {"value": paper_row[c]} for c in ("D", "offset", "angle", "angle_other")}
        fixed.update(L_other={"equals": "L"}, Kb_other={"equals": "Kb"})
        trained = "the paper's arrangement (separation 0.3, no offset, equal filaments at -5 deg)"
    for col, rule in fixed.items():
        want = row[rule["equals"]] if "equals" in rule else rule["value"]
        if math.isclose(row[col], want, rel_tol=1e-9, abs_tol=1e-12):
            continue
        option = OPTION_OF.get(filament, OPTION_OF["F1"])[col]
        if trained is None:
            return (f"{col} = {row[col]:g} (set by {option}), but the model {path} was trained with "
                    f"{col} = {rule.get('equals') or format(rule['value'], 'g')} in every row; it cannot tell "
                    f"arrangements apart in {col}")
        return (f"{col} = {row[col]:g} (set by {option}), but the model {path} was trained on {trained}; a model "
                "that knows the arrangement comes from an arrangement sweep: python -m tibm ml SWEEP/dataset.csv "
                "--out DIR, then --model DIR/arrangement_model.joblib")
    return None


def _outside(ranges: dict, values: dict) -> list[str]:
    """'k = v (trained on lo to hi)' for each input whose value lies outside the model's range."""
    return [f"{k} = {values[k]:g} (trained on {lo:g} to {hi:g})" for k, (lo, hi) in ranges.items()
            if k in values and not lo - 1e-9 * abs(lo) - 1e-12 <= values[k] <= hi + 1e-9 * abs(hi) + 1e-12]


def _within_training(models: dict, rows: dict, args) -> bool:
    """False (with the error printed) if an (L, Kb, G) model is asked outside the L, Kb, G and phi
    it was trained on and --extrapolate is not given; with it, a warning. (An arrangement model's
    own inputs are noted where it predicts.)"""
    for f, m in models.items():
        if "inputs" in m:
            continue
        row = rows.get(f, rows["F1"])
        outside = _outside(m.get("ranges", {}), {"L": row["L"], "Kb": row["Kb"], "G": row["G"],
                                                  "phi": args.mu * row["G"] * row["L"]**3 / row["Kb"]})
        if outside and not args.extrapolate:
            print(f"error: {f}: outside what the model was trained on: {'; '.join(outside)}; a classifier does "
                  "not extrapolate: pass --extrapolate to predict anyway", file=sys.stderr)
            return False
        if outside:
            print(f"warning: {f}: extrapolating: {'; '.join(outside)}", file=sys.stderr)
    return True


def predict_main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(
        prog="python -m tibm predict", description="Predict the orbit class of F1 and F2.",
        epilog="The arrangement options apply to a model trained on an arrangement sweep (arrangement_model.joblib, "
               "written by python -m tibm ml or study on such a sweep); a model on (L, Kb, G) predicts the paper's "
               "arrangement only.")
    p.add_argument("--length", type=_number("length", True), required=True, help="L (of both filaments, or F1's)")
    p.add_argument("--bending", type=_number("bending", True), required=True, help="Kb (of both filaments, or F1's)")
    p.add_argument("--shear-rate", type=_number("shear rate", True), required=True, help="G")
    p.add_argument("--mu", type=_number("mu", True), default=10.0, help="viscosity (default 10)")
    p.add_argument("--separation", type=_number("separation", False), default=PAPER_ARRANGEMENT["separation"],
                   help="F2's midpoint less F1's along the flow, at t = 0 (default 0.3)")
    p.add_argument("--offset", type=_number("offset", False), default=0.0,
                   help="F2's midpoint less F1's across the flow, at t = 0 (default 0)")
    p.add_argument("--angle", type=_number("angle", False), default=-5.0,
                   help="initial angle in degrees, of both filaments or F1's (default -5)")
    p.add_argument("--f2-length", type=_number("F2 length", True), help="F2's L (default: --length)")
    p.add_argument("--f2-bending", type=_number("F2 bending", True), help="F2's Kb (default: --bending)")
    p.add_argument("--f2-angle", type=_number("F2 angle", False), help="F2's initial angle (default: --angle)")
    p.add_argument("--extrapolate", action="store_true",
                   help="predict outside the L, Kb, G and phi the model was trained on (refused otherwise)")
    p.add_argument("--model", type=Path,
                   help=f"saved model (default {DEFAULT_OUT}/model.joblib, written by python -m tibm ml, "
                        f"else the committed study's {STUDY_MODEL})")
    args = p.parse_args(argv)
    import joblib

    looked = None
    if args.model is None:
        looked = [DEFAULT_OUT / "model.joblib", STUDY_MODEL]
        args.model = next((path for path in looked if path.exists()), looked[0])

    try:
        saved = joblib.load(args.model)
        models = saved["models"]
    except FileNotFoundError:
        where = f"looked for {' and '.join(map(str, looked))}" if looked else f"{args.model}: no such model"
        print(f"error: {where}; run python -m tibm ml DATASET.csv first, or pass --model PATH", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as exc:  # noqa: BLE001 - any unpickling failure is the same problem to the user
        print(f"error: {args.model}: not a tibm model ({type(exc).__name__})", file=sys.stderr)
        return EXIT_BAD_INPUT
    from .data import make_features

    rows = pair_inputs(args)
    paper = pair_inputs(argparse.Namespace(**{**vars(args), **PAPER_ARRANGEMENT, "f2_length": None,
                                              "f2_bending": None, "f2_angle": None}))
    for f, m in models.items():
        problem = _arrangement_problem(m, f, rows.get(f, rows["F1"]), paper.get(f, paper["F1"]), args.model)
        if problem:
            print(f"error: {f}: {problem}", file=sys.stderr)
            return EXIT_BAD_INPUT
    if not _within_training(models, rows, args):
        return EXIT_BAD_INPUT
    phi = args.mu * args.shear_rate * args.length**3 / args.bending
    print(f"L = {args.length:g}, Kb = {args.bending:g}, G = {args.shear_rate:g}, mu = {args.mu:g}: phi = {phi:.4g}")
    stands_for = saved.get("stands_for", {})  # one model for filaments with identical results
    for f, m in models.items():
        row = rows.get(f, rows["F1"])
        if "inputs" in m:
            X = [[row[k] for k in m["inputs"]]]
            outside = _outside(m["ranges"], row)
            if outside:
                print(f"note: {f}: outside the training range: {'; '.join(outside)}", file=sys.stderr)
            on = ", ".join(m["inputs"])
        else:
            X = make_features(m["features"], row["L"], row["Kb"], row["G"], args.mu)
            on = m["features"]
        proba = m["estimator"].predict_proba(X)[0]
        order = sorted(zip(m["classes"], proba), key=lambda cp: -cp[1])
        print(f"{' = '.join(stands_for.get(f, [f]))}: {order[0][0]}  (" + ", ".join(f"{c} {p:.2f}" for c, p in order if p > 0.005)
              + f"; {m['model']} on {on})")
    return 0
