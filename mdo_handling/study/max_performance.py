"""Study kind ``max_performance``: one concept per trade-off weight set (case study 2, §5.2).

Each weight set (Table 12: 0.7 on one attribute, 0.1 on the others, or any given in the
study) drives one ATC run with the weighted goal-programming objective of Eq. 5. Case
study 2 asks for "outright performance ... without considering the penalties suffered by
the other attributes"; in goal programming that is an optimistic goal (Hazare 2014, §5.5:
"the decision-maker specifies an optimistic target, or goal"): every attribute's goal is
the reference attribute improved by ``aspiration_percent`` (``y_a = A_ref,a + |A_ref,a|
p / 100``, the same rule as the brand targets). While no goal is reached,
``sum_a w_a |f_a - y_a| = sum_a w_a (y_a - f_a)``, i.e. the objective maximizes the
weighted sum of the attributes; the report says whether any goal was reached (then the
goal, not the weights, limited that attribute).

Report: Tables 13-15 and Figures 27-34 (:mod:`mdo_handling.reporting.concepts`) and the
finding of §5.2 (Figure 27): each concept is the best of all concepts in its own attribute
(the attribute with the largest weight).
"""

from __future__ import annotations

from typing import Any

from mdo_handling import ATTRIBUTES
from mdo_handling.study import schema as s
from mdo_handling.study.design_section import register_objective
from mdo_handling.study.kinds import StudyKind, register_kind

_WEIGHTS = s.section({a: s.number(f"{a} weight", minimum=0.0, maximum=1.0)
                      for a in ATTRIBUTES}, "One weight per attribute.", default=s.REQUIRED)

SECTION = s.section(
    {
        "market": s.path("Market-data YAML file whose tradeoff_weights (Table 12) are the "
                         "weight sets when weight_sets is empty.", default=None),
        "weight_sets": s.mapping_of(_WEIGHTS, "Named weight sets; empty: the market file's "
                                    "tradeoff_weights.", default={}),
        "sets": s.list_of(s.string(), "Names of the weight sets to run; empty: all.",
                          default=[]),
        "aspiration_percent": s.number(
            "Optimistic goal: every attribute's goal is the reference improved by this % "
            "(of |reference|); far beyond reach, so Eq. 5 maximizes the weighted attributes.",
            default=500.0, minimum=0.0),
        "published": s.path("The dissertation's metrics of these concepts (Table 13), "
                            "compared in the report.", default=None),
    },
    "One maximum-performance concept per trade-off weight set (case study 2).",
    default=s.REQUIRED,
    check=lambda sec, ctx, keypath: _check(sec, ctx, keypath),
)


def _check(sec: dict[str, Any], ctx: s.Context, keypath: tuple) -> None:
    """The weight sets exist (named ones, or the market file's); the published file."""
    from mdo_handling.study import checks

    checks.unique(ctx, (*keypath, "sets"), sec["sets"], "weight set")
    try:
        checks.loaded(ctx, lambda: weight_sets(sec))
    except KeyError as exc:
        ctx.add((*keypath, "sets" if sec["sets"] else "weight_sets"), exc.args[0])
    checks.published_file(ctx, sec["published"])


def weight_sets(section: dict[str, Any]) -> dict[str, dict[str, float]]:
    """Return the weight sets the section selects (Table 12 by default)."""
    sets = dict(section["weight_sets"])
    if not sets:
        if section["market"] is None:
            raise KeyError("max_performance: give weight_sets or a market file with "
                           "tradeoff_weights")
        from mdo_handling.market import load_market

        market = load_market(section["market"])
        sets = {n: dict(zip(ATTRIBUTES, map(float, w), strict=True))
                for n, w in market.tradeoff_weights.items()}
    chosen = section["sets"] or list(sets)
    unknown = [n for n in chosen if n not in sets]
    if unknown:
        from mdo_handling.study.checks import listing

        raise KeyError(f"unknown weight set(s) {listing(unknown)}; allowed: {listing(sets)}")
    return {n: sets[n] for n in chosen}


def focus(weights: dict[str, float]) -> str:
    """Return the attribute a weight set emphasizes (its largest weight)."""
    return max(ATTRIBUTES, key=lambda a: weights[a])


def objectives_of(study, reference_attributes: dict[str, float]) -> dict[str, dict[str, Any]]:
    """Weight set -> Eq. 5 objective with the common optimistic goal."""
    from mdo_handling.market import desired_targets
    from mdo_handling.study.concept_runs import goal_objective

    sec = study.section
    ref_vec = [reference_attributes[a] for a in ATTRIBUTES]
    goals = desired_targets(ref_vec, [sec["aspiration_percent"]] * len(ATTRIBUTES))
    goal = dict(zip(ATTRIBUTES, map(float, goals), strict=True))
    return {n: goal_objective(goal, w) for n, w in weight_sets(sec).items()}


def first_objective(study) -> dict[str, Any]:
    """The objective of the study's first weight set (what ``mdo-handling n2`` builds)."""
    from mdo_handling.study.concept_runs import reference_vehicle_attributes

    ref = reference_vehicle_attributes(study.data["design"]["vehicle"])
    return next(iter(objectives_of(study, ref["attributes"]).values()))


def run(study, folder, progress) -> dict[str, Any]:
    """Design one concept per weight set."""
    from mdo_handling.parallel import prepare_units
    from mdo_handling.study.concept_runs import (
        load_published,
        reference_vehicle_attributes,
        run_concepts,
        totals,
    )

    sec = study.section
    sets = weight_sets(sec)  # unknown set names fail before any model run
    published = load_published(sec["published"])
    prepare_units(len(sets))  # the workers start while the reference is computed
    progress("reference vehicle: metrics and attributes")
    ref = reference_vehicle_attributes(study.data["design"]["vehicle"])
    objectives = objectives_of(study, ref["attributes"])
    concepts = run_concepts(study, folder, progress, objectives)
    return {"kind": "max_performance", "aspiration_percent": sec["aspiration_percent"],
            "reference_attributes": ref["attributes"], "reference_metrics": ref["metrics"],
            "objectives": objectives, "concepts": concepts, "totals": totals(concepts),
            "published": published}


def findings(results: dict[str, Any]) -> list[dict[str, Any]]:
    """Each concept is the best in the attribute its weights emphasize (§5.2, Figure 27)."""
    from mdo_handling.reporting.concepts import rank_finding

    concepts = results["concepts"]
    if len(concepts) < 2:
        return []
    # the goal is the same for every concept (and out of reach), so the gaps to it say
    # nothing about the ranking: no targets in the reasons
    return [rank_finding(concepts, n, focus(o["weights"]), True)
            for n, o in results["objectives"].items() if n in concepts]


def report(folder, results: dict[str, Any]) -> None:
    """Write Tables 13-15, Figures 27-34, the findings and ``report.md``."""
    from mdo_handling.provenance import judged
    from mdo_handling.reporting.concepts import write_concept_report
    from mdo_handling.reporting.tables import markdown_table

    objectives = results["objectives"]
    rows = [[n, *(o["weights"][a] for a in ATTRIBUTES)] for n, o in objectives.items()]
    folder.write_table("weight_sets", ["concept", *ATTRIBUTES], rows, 3)
    goal = next(iter(objectives.values()))["targets"]
    reached = [(n, a) for n, r in results["concepts"].items() for a in ATTRIBUTES
               if r["final"]["attributes"][a] >= goal[a]]
    t = results["totals"]
    intro = (
        "Case study 2 (Hazare 2014, §5.2): maximum performance in one attribute. Each "
        "concept minimizes Eq. 5 with its trade-off weights (Table 12) and the optimistic "
        f"goal of every attribute {results['aspiration_percent']:g} % better than the "
        "reference: " + ", ".join(f"{a} {goal[a]:.3f}" for a in ATTRIBUTES) + ".\n\n"
        + markdown_table(["concept", *ATTRIBUTES], rows, 3)
        + ("\nNo concept reached a goal, so each objective maximized its weighted sum of "
           "attributes.\n" if not reached else
           "\nGoals reached (there the goal, not the weight, limited the attribute): "
           + ", ".join(f"{n} {a}" for n, a in reached) + ".\n")
        + f"\n\nCost: {t['wall_time_s']:.1f} s of ATC runs, {t['iterations']} ATC iterations, "
        f"{t['model_evaluations']} model evaluations.\n"
    )
    found = findings(results)
    failed = [f for f in found if not f["holds"]]
    notes = ("Each concept is the best in its own attribute, as in the dissertation's "
             "Figure 27.\n" if not failed else
             f"{len(failed)} of {len(found)} concepts are not the best in their own "
             "attribute. With 0.1 on each other attribute a concept may still trade its own "
             "attribute for the others when the model couples them strongly: every term of "
             "Table 5's FUN-TO-DRIVE is also in SPORTY with the same sign, so the Sporty "
             "concept (0.7 on sporty) pushes fun-to-drive as well, while the Fun-to-Drive "
             "concept spends part of its design on its 0.1-weighted attributes; with a small "
             "GA budget (fast profile) the concepts are also not converged (see the runs "
             "table).\n")
    write_concept_report(folder, results["concepts"],
                         title="Maximum-performance concepts (case study 2)", targets=None,
                         findings=found, intro=intro, notes=notes,
                         published=results.get("published"), published_table="Table 13",
                         judged=judged(results),
                         partial=bool(results.get("partial")))
    folder.write_json("findings.json", [{**f, "judged": judged(results)}
                                        for f in found])


register_objective("max_performance", first_objective)

KIND = register_kind(
    StudyKind("max_performance", SECTION, "One maximum-performance concept per trade-off "
              "weight set by ATC (case study 2).", shared=["design"], run=run,
              partial=True, report=report)
)
