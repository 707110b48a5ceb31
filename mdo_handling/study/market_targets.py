"""Study kind ``market_targets``: brand targets and weights from market research.

Case study 1, steps one to four: the reference vehicle's attributes (its metrics
normalized by themselves, or by another reference), the brands' % differences, desired
attribute targets and DNA weights.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from mdo_handling.study import schema as s
from mdo_handling.study.kinds import StudyKind, register_kind

ATTRS = ("sporty", "fun_to_drive", "comfort", "safety")

SECTION = s.section(
    {
        "market": s.path("Market-data YAML file (brand ratings), relative to this study."),
        "brands": s.list_of(s.string(), "Brands to report; empty means every brand.",
                            default=[]),
        "reference_metrics": s.mapping_of(
            s.number(), "Reference vehicle's metric values by metric id (units of the metric); "
            "absent ids use the metric plugin's reference value (Table 8).", default={}),
        "vehicle_metrics": s.mapping_of(
            s.number(), "Metric values of a vehicle to score against the reference; "
            "absent ids equal the reference.", default={}),
    },
    "Brand targets from market research.",
    default=s.REQUIRED,
    check=lambda sec, ctx, keypath: _check(sec, ctx, keypath),
)


def _check(sec: dict[str, Any], ctx: s.Context, keypath: tuple) -> None:
    """The market file loads and has the brands; metric ids are known."""
    from mdo_handling.study import checks

    checks.market_brands(ctx, (*keypath, "brands"), sec["market"], sec["brands"])
    ids = checks.metric_ids(with_attributes_only=True)
    for key in ("reference_metrics", "vehicle_metrics"):
        checks.known(ctx, (*keypath, key), {k: k for k in sec[key]}, ids, "metric")


def run(study, folder, progress) -> dict[str, Any]:
    """Compute the market report of the study's market file."""
    from mdo_handling.market import market_report

    sec = study.section
    progress(f"market research from {sec['market']}")
    return market_report(sec["market"], sec["brands"] or None, sec["reference_metrics"] or None,
                         sec["vehicle_metrics"] or None)


def report(folder, results: dict[str, Any]) -> None:
    """Write the tables, the spider diagram of the targets and ``report.md``."""
    from mdo_handling.reporting.figures import attribute_spider
    from mdo_handling.reporting.tables import markdown_table

    brands = results["brands"]
    tables = {
        "percent_difference": ("% difference from the reference brand (Table 2)", 1),
        "dna_weights": ("Brand DNA weights (Table 3)", 3),
        "desired_targets": ("Desired attribute targets (case study 1, step three)", 3),
    }
    sections = [
        "# Brand targets from market research\n",
        f"Market data: `{Path(results['market_file']).name}`; reference brand "
        f"**{results['reference_brand']}**.\n",
        "## Reference vehicle attributes (Eq. 2)\n",
        markdown_table(["", *ATTRS],
                       [["reference", *(results["reference_attributes"][a] for a in ATTRS)]]),
    ]
    for key, (title, digits) in tables.items():
        rows = [[b, *(d[key][a] for a in ATTRS)] for b, d in brands.items()]
        folder.write_table(key, ["brand", *ATTRS], rows, digits)
        sections += [f"\n## {title}\n", markdown_table(["brand", *ATTRS], rows, digits)]
    series = {"reference": results["reference_attributes"]}
    series.update({b: d["desired_targets"] for b, d in brands.items()})
    folder.write_figure("targets_spider", attribute_spider(series, title="Desired attributes"))
    best = {a: max(brands, key=lambda b, a=a: brands[b]["desired_targets"][a]) for a in ATTRS}
    sections += [
        "\n## Reading\n",
        "Highest desired target per attribute: "
        + ", ".join(f"{a}: **{b}**" for a, b in best.items()) + ".\n",
        "\n![desired attributes](figures/targets_spider.png)\n",
    ]
    folder.write_text("report.md", "\n".join(sections))


KIND = register_kind(
    StudyKind("market_targets", SECTION, "Brand DNA weights and desired attribute targets "
              "from market research (case study 1, steps one to four).", run=run, report=report)
)
