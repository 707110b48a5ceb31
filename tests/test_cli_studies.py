"""Every shipped study's fast run through the CLI: provenance, banner, units, HTML report in
headless Chromium, templates, the catalogue, comparisons and ``--json`` on every verb.

The runs are the session's (``fast_run`` in conftest.py): each shipped study once, with
``-q``, so these checks add no study run of their own except one second Pareto run (seed 1)
that ``compare`` needs.
"""

from __future__ import annotations

import csv
import hashlib
import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest
import yaml

from mdo_handling import __version__
from mdo_handling.cli import main
from mdo_handling.study import KINDS, ensure_builtin_kinds, load_study

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[1]
STUDIES = sorted(p.stem for p in (ROOT / "studies").glob("*.yaml"))
CONCEPT_STUDIES = ("brand_concepts", "max_performance")
ensure_builtin_kinds()  # every kind, also the lazily registered ones, in the parameters


def _json(capsys, argv: list[str]) -> dict:
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def _has_fast(name: str) -> bool:
    data = yaml.safe_load((ROOT / "studies" / f"{name}.yaml").read_text())
    return "fast" in (data.get("profiles") or {})


@pytest.mark.parametrize("name", STUDIES)
def test_fast_run_is_quiet_and_carries_its_provenance(fast_run, name):
    run = fast_run(name)
    assert run.exit_code == 0, run.stderr
    if name not in ("brand_concepts", "max_performance"):  # sub-runs of bandwidth
        assert run.stderr == "" and run.stdout == ""  # -q: nothing at all, no library warning
    results = json.loads((run.folder / "results.json").read_text())
    status = json.loads((run.folder / "status.json").read_text())
    prov = results["provenance"]
    assert status["provenance"] == prov and status["state"] == "finished"
    study = ROOT / "studies" / f"{name}.yaml"
    assert prov["tool"] == "mdo-handling" and prov["version"] == __version__
    assert prov["study_file"] == study.name
    assert prov["study_sha256"] == hashlib.sha256(study.read_bytes()).hexdigest()
    assert prov["profile"] == ("fast" if _has_fast(name) else None)
    assert prov["seed"] == 0 and prov["kind"] == yaml.safe_load(study.read_text())["kind"]
    assert re.match(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d", prov["date"])
    assert "Python" in prov["platform"]
    assert prov["command_line"].startswith("mdo-handling run ")
    assert re.fullmatch(r"[0-9a-f]{40}(-dirty)?", prov["git_commit"])  # a source checkout
    if name in CONCEPT_STUDIES:
        assert set(prov["seeds"]) == set(results["concepts"])
    report = (run.folder / "report.md").read_text()
    assert "**Provenance**" in report and prov["study_sha256"][:16] in report
    banner = "budget-limited run: profile `fast` lowers the study's budget"
    assert (banner in report) == _has_fast(name) == prov["budget_limited"]
    if name in CONCEPT_STUDIES:
        assert "## Findings (not judged: budget-limited run)" in report
        found = json.loads((run.folder / "findings.json").read_text())
        assert found and not any(f["judged"] for f in found)
        assert "| yes |" not in report.split("## Findings")[1].split("\n## ")[0]
    body = report.replace(prov["command_line"], "")  # the command line is as typed
    assert str(ROOT) not in body  # no machine paths in the report itself
    assert (run.folder / "report.html").is_file()


@pytest.mark.parametrize("name", STUDIES)
def test_every_units_column_is_filled_with_one_unitless_spelling(fast_run, name):
    tables = sorted((fast_run(name).folder / "tables").glob("*.csv"))
    assert tables
    with_units = 0
    for path in tables:
        with path.open(newline="") as fh:
            rows = list(csv.DictReader(fh))
        if rows and "units" in rows[0]:
            with_units += 1
            cells = {r["units"] for r in rows}
            assert "" not in cells and "unitless" not in cells and "None" not in cells, path
        for row in rows:
            assert not any(v in ("True", "False", "1000000000.0") for v in row.values()), path
    if name == "pareto_selection":
        heads = {p.stem: p.read_text().splitlines()[0] for p in tables}
        assert all(heads[s].split(",")[1] == "units" for s in heads
                   if s.startswith(("pick_designs_", "pick_metrics_")))


def test_ga_generations_in_the_recorder(fast_run):
    import openmdao.api as om

    folder = fast_run("pareto_selection").folder
    results = json.loads((folder / "results.json").read_text())
    for mode, res in results["modes"].items():
        reader = om.CaseReader(str(folder / f"cases_{mode}.sql"))
        cases = [reader.get_case(c) for c in reader.list_cases("driver", out_stream=None)]
        summaries = [json.loads(c.msg) for c in cases]
        generations = [s["generation"] for s in summaries if not s.get("final")]
        assert generations == list(range(1, res["ga"]["generations"] + 1))
        assert summaries[-1]["final"] and all("best" in s for s in summaries)
        assert all(s["pop_size"] == results["ga"]["pop_size"] for s in summaries[:-1])


def test_one_colour_per_concept_in_the_figures_of_a_real_run(fast_run):
    import matplotlib.colors as mcolors
    import matplotlib.pyplot as plt

    from mdo_handling.reporting import concepts as rc
    from tests.test_report_presentation import _colours_by_gid

    results = json.loads((fast_run("brand_concepts").folder / "results.json").read_text())
    concepts = results["concepts"]
    palette = {n: mcolors.to_hex(c) for n, c in rc.palette(concepts).items()}
    names = list(next(iter(concepts.values()))["final"]["variables"])
    for fig in (rc.attribute_chart(concepts, "t"), rc.variable_change_chart(concepts, names, "t"),
                rc.tire_figure(concepts)):
        seen = _colours_by_gid(fig)
        assert {c: seen[c] for c in concepts} == {c: {palette[c]} for c in concepts}
        plt.close(fig)


def _chromium() -> str:
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    assert exe, "headless Chromium is needed (.ci/run installs the Debian package)"
    return exe


@pytest.mark.parametrize("name", ["pareto_selection", "brand_concepts"])
def test_html_report_in_headless_chromium(fast_run, tmp_path, name):
    folder = fast_run(name).folder
    page = folder / "report.html"
    html = page.read_text()
    report = (folder / "report.md").read_text()
    assert "src=\"figures/" not in html  # self-contained: every figure embedded
    assert html.count("data:image/png;base64,") == report.count("](figures/") >= 4
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars"]
    dom = subprocess.run([_chromium(), *flags, "--virtual-time-budget=5000", "--dump-dom",
                          page.as_uri()], capture_output=True, text=True, timeout=180).stdout
    figures = int(re.search(r'data-figures="(\d+)"', dom).group(1))
    decoded = int(re.search(r'data-figures-decoded="(\d+)"', dom).group(1))
    assert figures == decoded == html.count("<img")  # every embedded figure decodes
    for heading in re.findall(r"^## (.+)$", report, flags=re.M):
        assert f">{heading}</h2>" in dom, heading  # every section, and in the contents
        assert f">{heading}</a>" in dom, heading
    shot = tmp_path / "report_first_page.png"
    subprocess.run([_chromium(), *flags, "--window-size=1280,1600", f"--screenshot={shot}",
                    page.as_uri()], capture_output=True, timeout=180, check=True)
    assert shot.read_bytes()[:4] == b"\x89PNG" and shot.stat().st_size > 20_000


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_init_template_validates_and_is_the_shipped_study(capsys, tmp_path, kind):
    out = tmp_path / f"{kind}.yaml"
    made = _json(capsys, ["init", kind, "--out", str(out), "--json"])
    assert made == {"file": str(out), "kind": kind}
    text = out.read_text()
    assert text.startswith(f"# mdo-handling study template: {kind}") and text.count("\n# ") > 10
    checked = _json(capsys, ["validate", str(out), "--json"])
    assert checked["valid"] and checked["kind"] == kind
    # the template runs as the shipped study does: the same expanded study, every profile
    shipped = ROOT / "studies" / f"{kind}.yaml"
    profile = "fast" if _has_fast(kind) else None
    assert load_study(out, profile).data == load_study(shipped, profile).data
    assert main(["init", kind, "--out", str(out)]) == 2  # never overwrites unasked


def test_init_template_runs(capsys, tmp_path):
    out = tmp_path / "market.yaml"
    assert main(["init", "market_targets", "--out", str(out)]) == 0
    summary = _json(capsys, ["run", str(out), "--out", str(tmp_path / "run"), "-q", "--json"])
    assert summary["state"] == "finished" and "report.html" in summary["files"]
    assert summary["provenance"]["study_file"] == "market.yaml"


def test_variables_json_lists_the_catalogue(capsys):
    listing = _json(capsys, ["variables", "--json"])
    by_name = {e["name"]: e for e in listing["variables"]}
    ratio = by_name["steering_ratio"]
    assert (ratio["units"], ratio["lower"], ratio["upper"], ratio["level"]) == ("-", 12.3, 20.5, 1)
    assert by_name["lat_force_compliance_steer_front"]["units"] == "deg/N"
    assert by_name["lat_force_compliance_steer_front"]["axle"] == "front"
    tie = next(e for e in listing["components"] if e["name"] == "tie_rod"
               and e["owner"] == "double_wishbone")
    assert tie["default"] == "rigid" and tie["level"] == 2 and tie["units"] == "N/mm"
    moving = [e for e in listing["components"] if e["kind"] == "hardpoint" and e["lower"]]
    assert moving and all(u - lo == pytest.approx(50.0) for e in moving
                          for lo, u in zip(e["lower"], e["upper"], strict=True))
    assert len(listing["metrics"]) == 21
    assert main(["variables"]) == 0 and "steering_ratio" in capsys.readouterr().out


def test_compare_two_real_runs(capsys, fast_run, tmp_path):
    a = fast_run("pareto_selection").folder
    b = tmp_path / "seed1"
    summary = _json(capsys, ["run", str(ROOT / "studies" / "pareto_selection.yaml"),
                             "--profile", "fast", "--seed", "1", "--out", str(b), "-q",
                             "--json"])
    assert summary["provenance"]["seed"] == 1
    out = tmp_path / "cmp.md"
    cmp = _json(capsys, ["compare", str(a), str(b), "--json", "--out", str(out)])
    assert cmp["runs"]["a"]["seed"] == 0 and cmp["runs"]["b"]["seed"] == 1
    assert "different seeds: 0 (A) and 1 (B)" in cmp["warnings"]
    assert "metrics: BMW" in cmp["designs"] and not cmp["only_a"]
    ra = json.loads((a / "results.json").read_text())
    rb = json.loads((b / "results.json").read_text())
    row = next(r for r in cmp["rows"] if r["design"] == "attributes: MINI"
               and r["section"] == "variables" and r["name"] == "steering_ratio")
    va = ra["modes"]["attributes"]["picks"]["MINI"]["design"]["steering_ratio"]
    vb = rb["modes"]["attributes"]["picks"]["MINI"]["design"]["steering_ratio"]
    assert (row["a"], row["b"], row["units"]) == (va, vb, "-")
    assert row["change_percent"] == pytest.approx(100 * (vb - va) / abs(va))
    assert "## Variables" in out.read_text()
    # runs of different profiles and kinds are flagged
    other = _json(capsys, ["compare", str(a), str(fast_run("market_targets").folder),
                           "--json"])
    assert "different profiles: 'fast' (A) and None (B)" in other["warnings"]
    assert any(w.startswith("different study kinds") for w in other["warnings"])
    report = _json(capsys, ["report", str(b), "--json"])
    assert report["state"] == "finished" and "report.md" in report["files"]


def test_json_on_the_other_verbs(capsys, tmp_path):
    study = str(ROOT / "studies" / "benchmark_match.yaml")
    n2 = _json(capsys, ["n2", study, "--out", str(tmp_path / "n2.html"), "--json"])
    assert Path(n2["file"]).is_file()
    assert "oneOf" in _json(capsys, ["schema"])
    assert "mdo_handling.metrics" in _json(capsys, ["plugins", "--json"])["plugins"]
    check = _json(capsys, ["check", str(ROOT / "studies" / "brand_concepts.yaml"),
                           "--profile", "fast", "--json"])
    assert check["model"] == "vehicle ATC hierarchy" and "out_of_order" in check["checks"]
    from mdo_handling.check import study_name

    assert study_name("level2.compliance_front.analysis") == "level 2, element compliance_front"
    assert all(set(f) == {"check", "level", "message", "where"} for f in check["findings"])
    assert sum(check["counts"].values()) == len(check["findings"])
    none = _json(capsys, ["check", str(ROOT / "studies" / "market_targets.yaml"), "--json"])
    assert none["model"] is None and none["findings"] == []
