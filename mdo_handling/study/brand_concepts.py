"""Study kind ``brand_concepts``: one chassis concept per brand (case study 1, §5.1).

For each brand of a market-data file the desired attribute targets (Table 2's % differences
applied to the reference vehicle's attributes) and the DNA weights (Table 3) make the
weighted goal-programming objective of Eq. 5, ``min sum_a w_a |f_a(x) - y_a|``, which
drives one ATC run (:func:`mdo_handling.vehicle.design.run_vehicle_design`) on the common
architecture of the study's ``design`` section. The reference attributes are the reference
vehicle's metrics computed by our model normalized by themselves (case study 1, step one).

Report: Figures 14-26 and Tables 9-11 (:mod:`mdo_handling.reporting.concepts`) and a
findings section checking the dissertation's qualitative results (§5.1): MINI best in
sporty and fun-to-drive, Lexus best in comfort, Volvo best in safety, Toyota least sporty
(and, from the same paragraph, MINI least safe and least comfortable, Toyota least
fun-to-drive).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from mdo_handling import ATTRIBUTES
from mdo_handling.study import schema as s
from mdo_handling.study.design_section import register_objective
from mdo_handling.study.kinds import StudyKind, register_kind

SECTION = s.section(
    {
        "market": s.path("Market-data YAML file (brand ratings), relative to this study."),
        "brands": s.list_of(s.string(), "Brands to design a concept for; empty means every "
                            "brand of the market file except the reference.", default=[]),
        "published": s.path("The dissertation's metrics of these concepts (Table 9), "
                            "compared in the report.", default=None),
    },
    "One concept per brand from its market targets and DNA weights (case study 1).",
    default=s.REQUIRED,
    check=lambda sec, ctx, keypath: _check(sec, ctx, keypath),
)


def _check(sec: dict[str, Any], ctx: s.Context, keypath: tuple) -> None:
    """Brands of the market file (not the reference, none twice); the published file."""
    from mdo_handling.study import checks

    checks.market_brands(ctx, (*keypath, "brands"), sec["market"], sec["brands"],
                         reference_allowed=False)
    checks.published_file(ctx, sec["published"])

FINDINGS = (
    # (concept, attribute, best?) - Hazare (2014) §5.1, text after Figure 14.
    ("MINI", "sporty", True),
    ("MINI", "fun_to_drive", True),
    ("Lexus", "comfort", True),
    ("Volvo", "safety", True),
    ("Toyota", "sporty", False),
    ("Toyota", "fun_to_drive", False),
    ("MINI", "safety", False),
    ("MINI", "comfort", False),
)
"""The dissertation's qualitative findings of case study 1; the first five are the issue's."""


def brand_objectives(market_file: str, brands: list[str],
                     reference_attributes: dict[str, float]) -> dict[str, dict[str, Any]]:
    """Return brand -> Eq. 5 objective (desired targets and DNA weights)."""
    import numpy as np

    from mdo_handling.market import load_market
    from mdo_handling.study.concept_runs import goal_objective

    market = load_market(market_file)
    chosen = brands or market.brands
    unknown = [b for b in chosen if b not in market.ratings or b == market.reference_brand]
    if unknown:
        raise KeyError(f"brand_concepts.brands: unknown brand(s) {', '.join(unknown)} in "
                       f"{market_file}; allowed: {', '.join(market.brands)}")
    ref = np.array([reference_attributes[a] for a in ATTRIBUTES])
    out = {}
    for b in chosen:
        targets = dict(zip(ATTRIBUTES, market.desired_targets(b, ref), strict=True))
        weights = dict(zip(ATTRIBUTES, market.dna_weights(b), strict=True))
        out[b] = goal_objective(targets, weights)
    return out


def run(study, folder, progress) -> dict[str, Any]:
    """Design one concept per brand; return the targets, weights and every concept."""
    from mdo_handling.parallel import prepare_units
    from mdo_handling.study.concept_runs import (
        load_published,
        reference_vehicle_attributes,
        run_concepts,
        totals,
    )

    sec = study.section
    published = load_published(sec["published"])
    prepare_units(len(sec["brands"]))  # the workers start while the reference is computed
    progress("reference vehicle: metrics and attributes (case study 1, step one)")
    ref = reference_vehicle_attributes(study.data["design"]["vehicle"])
    objectives = brand_objectives(sec["market"], sec["brands"], ref["attributes"])
    concepts = run_concepts(study, folder, progress, objectives)
    return {"kind": "brand_concepts", "market_file": sec["market"],
            "reference_attributes": ref["attributes"], "reference_metrics": ref["metrics"],
            "objectives": objectives, "concepts": concepts, "totals": totals(concepts),
            "published": published}


def findings(results: dict[str, Any]) -> list[dict[str, Any]]:
    """Check :data:`FINDINGS` on the concepts that were designed."""
    from mdo_handling.reporting.concepts import rank_finding

    concepts = results["concepts"]
    targets = {n: o["targets"] for n, o in results["objectives"].items()}
    return [rank_finding(concepts, c, a, best, targets, results["objectives"])
            for c, a, best in FINDINGS if c in concepts and len(concepts) > 1]


def report(folder, results: dict[str, Any]) -> None:
    """Write Tables 9-11, Figures 14-26, the findings and ``report.md``."""
    from mdo_handling.provenance import judged
    from mdo_handling.reporting.concepts import write_concept_report
    from mdo_handling.reporting.tables import markdown_table

    objectives = results["objectives"]
    rows = [[b, *(o["targets"][a] for a in ATTRIBUTES), *(o["weights"][a] for a in ATTRIBUTES)]
            for b, o in objectives.items()]
    headers = ["brand", *(f"target {a}" for a in ATTRIBUTES), *(f"weight {a}" for a in ATTRIBUTES)]
    folder.write_table("objectives", headers, rows, 3)
    t = results["totals"]
    intro = (
        "Case study 1 (Hazare 2014, §5.1): one chassis concept per brand on the common "
        "architecture. Each concept minimizes Eq. 5, the DNA-weighted sum of "
        "|achieved - desired| attributes, by ATC over the vehicle and the redesigned axles.\n\n"
        f"Market data: `{Path(results['market_file']).name}`. Reference attributes (our model's "
        "reference metrics normalized by themselves): "
        + ", ".join(f"{a} {results['reference_attributes'][a]:.3f}" for a in ATTRIBUTES)
        + ".\n\nTargets and weights (`tables/objectives.md`):\n\n"
        + markdown_table(headers, rows, 3)
        + f"\n\nCost: {t['wall_time_s']:.1f} s of ATC runs, {t['iterations']} ATC iterations, "
        f"{t['model_evaluations']} model evaluations; converged: "
        + ", ".join(f"{n} {'yes' if c else 'no'}" for n, c in t["converged"].items()) + ".\n"
    )
    found = findings(results)
    failed = [f for f in found if not f["holds"]]
    notes = (
        "All checked findings hold.\n" if not failed else
        f"{len(failed)} of {len(found)} findings do not hold. The desired targets already "
        "rank the brands as the market data does (Table 2), so a finding fails when the "
        "ATC design did not reach its targets closely enough to keep that order: see the "
        "achieved-minus-target numbers above, the convergence column below and the GA "
        "budget in `study.expanded.yaml` (a fast profile is far below the dissertation's "
        "budget). Our metric model also differs from the dissertation's in places "
        "(docs/vehicle_metrics.md), so the reachable attribute ranges differ.\n"
    )
    write_concept_report(folder, results["concepts"], title="Brand concepts (case study 1)",
                         targets={n: o["targets"] for n, o in objectives.items()},
                         findings=found, intro=intro, notes=notes,
                         published=results.get("published"), published_table="Table 9",
                         judged=judged(results),
                         partial=bool(results.get("partial")))
    folder.write_json("findings.json", [{**f, "judged": judged(results)}
                                        for f in found])


def first_objective(study) -> dict[str, Any]:
    """The objective of the study's first brand (what ``mdo-handling n2`` builds)."""
    from mdo_handling.study.concept_runs import reference_vehicle_attributes

    ref = reference_vehicle_attributes(study.data["design"]["vehicle"])
    objectives = brand_objectives(study.section["market"], study.section["brands"],
                                  ref["attributes"])
    return next(iter(objectives.values()))


register_objective("brand_concepts", first_objective)

KIND = register_kind(
    StudyKind("brand_concepts", SECTION, "One chassis concept per brand from market targets "
              "and DNA weights by ATC (case study 1).", shared=["design"], run=run,
              partial=True, report=report)
)
