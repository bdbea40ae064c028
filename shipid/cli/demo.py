"""``shipid demo``: the whole loop on the bundled campaigns."""
from __future__ import annotations

import sys
from pathlib import Path

from shipid.cli.common import RAW

HELP = """Run the whole loop on the bundled sample campaigns: fit the models to each campaign (both kinds
to the ships; to the semi-submersible rig the lagrangian model with its low-speed drag fitted), export
the vessel files to models/ (a file that would change only in its provenance date is left as it is,
so a rerun leaves models/ untouched), compare the models on held-out runs (report.html), and run
the bundled pipelines when they are installed.

example:
  shipid demo --datasets datasets --models-dir models -o out/demo
"""

CAMPAIGNS = ("container_son_nomoto", "mariner", "kvlcc2_static", "semisub_rig")

#: campaigns run at station-keeping speeds (0-1.5 m/s): the lagrangian model fits its low-speed drag and
#: the decay of it (estimator nonlinear, as `shipid fit --estimator nonlinear`); the Abkowitz expansion
#: about U0 is singular at rest and is not fitted
LOW_SPEED_CAMPAIGNS = ("semisub_rig",)


def register(sub):
    p = sub.add_parser("demo", help="the whole loop on the bundled data", description=HELP, formatter_class=RAW)
    p.add_argument("--datasets", default="datasets", help="folder of the bundled campaigns")
    p.add_argument("--models-dir", default="models", help="where to write the vessel files")
    p.add_argument("--pipelines", default="pipelines", help="folder of the pipeline definitions")
    p.add_argument("-o", "--output", default="out/demo", help="output folder")
    p.set_defaults(func=run)


def run(args) -> int:
    from shipid.data import read_campaign
    from shipid.workflow.compare import compare_stage, write_comparison_report
    from shipid.workflow.demo import write_index
    from shipid.workflow.fit import export_stage, fit_stage, harmonic_analysis

    datasets, models_dir, out = Path(args.datasets), Path(args.models_dir), Path(args.output)
    present = [name for name in CAMPAIGNS if (datasets / name).is_dir()]
    if not present:
        from shipid.errors import InputError

        # outside the repository there is no sample data: say so instead of writing an empty report
        raise InputError(f"none of the sample campaigns ({', '.join(CAMPAIGNS)}) is in {datasets.resolve()}",
                         column="--datasets", expected="the repository's datasets/ folder (run `shipid demo` from a "
                         "clone of the repository, or give --datasets PATH/TO/datasets)")
    for name in CAMPAIGNS:
        if name not in present:
            print(f"shipid demo: warning: {datasets / name} is missing: that campaign is left out", file=sys.stderr)
    reports = []
    for name in CAMPAIGNS:
        folder = datasets / name
        if not folder.is_dir():
            continue
        campaign = read_campaign(folder)
        print(campaign.describe())
        fits = {}
        for kind, (model, estimator) in _exported_models(name, campaign).items():
            result = fits[kind] = fit_stage(campaign, model, estimator)
            target = models_dir / f"{name}_{kind}.vessel.json"
            # an unchanged fit keeps the file as it is (its date too): a rerun leaves models/ clean
            wrote = export_stage(result, target, keep_unchanged=True)[1]
            r2 = ", ".join(f"{d} {m['r2']:.4f}" for d, m in result.metrics.items())
            print(f"  fitted {kind:10s}: R² {r2}  -> {target}{'' if wrote else ' (unchanged)'}")
            auto = result.settings.get("auto_links")
            if auto:
                print(f"    {', '.join(auto['links'])} linked to the u² terms by momentum theory (the campaign's rudder "
                      "runs are at one propeller loading): see the fit's warnings")
        models = _compared_models(name, campaign, fits)
        comparison = compare_stage(campaign, models, folds=5)
        path = write_comparison_report(comparison, out / name, *harmonic_analysis(campaign))
        for kind in models:
            r2 = ", ".join(f"{d} {m['r2']:.4f}" for d, m in comparison.heldout_metrics[kind].items())
            print(f"  held-out ({comparison.scheme}) {kind:10s}: R² {r2}")
        reports.append(path)
    from shipid.cli.run import load_pipeline, run as run_pipeline, study_runners

    candidates = sorted(Path(args.pipelines).glob("*.toml")) if Path(args.pipelines).is_dir() else []
    # thruster layouts and scenario data live beside the pipeline definitions: run only the latter
    pipelines = [p for p in candidates if set(load_pipeline(p)) & set(study_runners())]
    if pipelines:
        for pipeline in pipelines:
            print(f"running pipeline {pipeline} ...", flush=True)
            ns = type("Args", (), {"pipeline": str(pipeline), "output": str(out / pipeline.stem)})
            run_pipeline(ns)
    print()
    all_reports = reports + sorted(p for p in out.rglob("report.html") if p not in reports)
    index = write_index(out, all_reports)
    for path in all_reports:
        print(f"report: {path.resolve()}")
    print(f"index of the reports: {index.resolve()}")
    return 0


def _exported_models(name: str, campaign) -> dict:
    """kind -> (model, estimator) fitted to the campaign and written to models/NAME_KIND.vessel.json."""
    from shipid.identify import NonlinearLS
    from shipid.models import model_for_campaign

    if name in LOW_SPEED_CAMPAIGNS:
        return {"lagrangian": (model_for_campaign("lagrangian", campaign, low_speed="fit"), NonlinearLS())}
    # the default estimator, as `shipid fit` uses it: physical signs where they cost nothing in-sample
    return {kind: (model_for_campaign(kind, campaign), None) for kind in ("lagrangian", "abkowitz")}


def _compared_models(name: str, campaign, fits: dict) -> dict:
    """name -> model compared on held-out runs (each fold refitted by the default estimator).

    A low-speed campaign's lagrangian model keeps the decay constant its full fit found (one scalar:
    refitting it in every fold would multiply the comparison's time by ~30 and move nothing) and is set
    against the same model with the default low-speed drag, matched at 0.1·U0 as for a ship's campaign.
    """
    from shipid.models import model_for_campaign

    models = {kind: fit.model for kind, fit in fits.items()}
    if name in LOW_SPEED_CAMPAIGNS:
        models["lagrangian_matched"] = model_for_campaign("lagrangian", campaign)
    return models
