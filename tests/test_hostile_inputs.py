"""Hostile and broken inputs: each is refused with exit 2, naming the file (and line).

Every case runs the real CLI in-process (``main([...])``) on a copy of ``studies/`` with one
thing broken, and checks: exit code 2, the file named (``file:line:`` where the problem has a
line), the expected message, no traceback, and a time and (Python-heap) memory bound. The
cases cover the list of issue 18 and more: parser bombs, encodings, YAML oddities, types,
cross-field checks of every section, every profile, referenced files and the CLI's own
arguments. ``run`` is checked to refuse before it creates its folder.
"""

from __future__ import annotations

import shutil
import time
import tracemalloc
from dataclasses import dataclass
from pathlib import Path

import pytest

from mdo_handling.cli import main

STUDIES = Path(__file__).resolve().parents[1] / "studies"
TIME_BOUND_S = 20.0  # generous: the machine is shared; a parser bomb is refused in ~0.1 s
MEMORY_BOUND_MB = 60.0  # Python heap peak of one refusal


@pytest.fixture(scope="module")
def tree(tmp_path_factory) -> Path:
    """A private copy of studies/ (the cases write broken files beside the real ones)."""
    root = tmp_path_factory.mktemp("hostile").resolve() / "studies"
    shutil.copytree(STUDIES, root, ignore=shutil.ignore_patterns("*_out", "runs"))
    return root


def _text(name: str) -> str:
    return (STUDIES / name).read_text(encoding="utf-8")


BC = _text("brand_concepts.yaml")
MT = _text("market_targets.yaml")


def _sub(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def _design(extra: str) -> str:
    """brand_concepts.yaml with ``extra`` (indented lines) added to its design section."""
    return _sub(BC, "  redesigned_axles: [front]\n", "  redesigned_axles: [front]\n" + extra)


def _billion_laughs() -> str:
    lines = ["a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    for i in range(1, 16):
        prev, cur = chr(96 + i), chr(97 + i)
        lines.append(f"{cur}: &{cur} [" + ", ".join([f"*{prev}"] * 9) + "]")
    return "\n".join(lines) + "\n"


@dataclass
class Case:
    """One hostile input: the file's content, the marker of the line named, the message."""

    id: str
    content: str | bytes
    message: str
    marker: str | None = None  # text on the line the error must name; None: no line
    name: str = "study.yaml"
    verb: tuple[str, ...] = ("validate",)

    def line(self) -> int | None:
        if self.marker is None:
            return None
        text = self.content if isinstance(self.content, str) else self.content.decode(
            "utf-8", "replace")
        return next(i for i, ln in enumerate(text.splitlines(), 1) if self.marker in ln)


CASES = [
    # -- parser limits and YAML oddities ---------------------------------------------------
    Case("billion_laughs", _billion_laughs(), "aliases expand to more than", "e: &e"),
    Case("deep_flow_nesting", "[" * 100_000, "nesting depth", "["),
    Case("deep_block_nesting", "".join("  " * i + "k:\n" for i in range(200)),
         "nested deeper than 64", None),
    Case("recursive_alias", "kind: &k [*k]\n", "recursive alias", "kind:"),
    Case("too_many_aliases", "a: &x 1\nb: [" + ", ".join(["*x"] * 150) + "]\n",
         "more than 100 aliases", "b: ["),
    Case("merge_key_bomb", "a: &a {x: 1}\nb: {<<: [" + ", ".join(["*a"] * 150) + "]}\n",
         "more than 100 aliases", "b: {"),
    Case("duplicate_key", _sub(BC, "seed: 0\n", "seed: 0\nseed: 7\n"), "duplicate key 'seed'",
         "seed: 7"),
    Case("duplicate_nested_key", _sub(BC, "    pop_size: 24\n", "    pop_size: 24\n"
                                      "    pop_size: 30\n"), "duplicate key 'pop_size'",
         "pop_size: 30"),
    Case("python_tag", _sub(BC, "name: Brand", "name: !!python/object/apply:os.system "
                            "['echo hi']\nx: Brand"), "is not allowed", "os.system"),
    Case("python_scalar_tag", _sub(BC, "seed: 0", "seed: !!python/name:os.system ''"),
         "is not allowed", "python/name"),
    Case("unknown_tag", _sub(BC, "seed: 0", "seed: !custom 0"), "is not allowed", "!custom"),
    Case("set_tag", _sub(BC, "seed: 0", "seed: !!set {a, b}"), "is not allowed", "!!set"),
    Case("two_documents", BC + "---\nkind: market_targets\n", "another document", "---"),
    Case("control_character", _sub(BC, "name: Brand", "name: \x07Brand"),
         "control characters", "name:"),
    Case("tab_indentation", _sub(BC, "  vehicle: vehicles", "\tvehicle: vehicles"),
         "YAML syntax error", None),
    Case("unterminated_quote", _sub(BC, "name: Brand", 'name: "Brand'), "YAML syntax error",
         None),
    Case("complex_key", "? [a, b]\n: 1\n", "a key must be a scalar", "? [a, b]"),
    Case("alias_of_a_list_as_key", "a: &l [1, 2]\nb: {*l : 3}\n", "a key must be a scalar",
         "b: {"),
    Case("empty_file", "", "must be a mapping"),
    Case("top_level_list", "- kind\n- seed\n", "must be a mapping"),
    Case("top_level_scalar", "just text\n", "must be a mapping"),
    # -- encodings ------------------------------------------------------------------------
    Case("latin1_bytes", _sub(BC, "name: Brand", "name: Br\u00e4nd").encode("latin-1"),
         "not UTF-8", "# Case study 1"),
    Case("utf16", BC.encode("utf-16"), "not UTF-8", None),
    Case("png_bytes", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "not UTF-8", None),
    # -- numbers and types -----------------------------------------------------------------
    Case("huge_integer", _sub(BC, "seed: 0", "seed: " + "9" * 5000), "cannot read the value",
         "seed: 999"),
    Case("infinite_seed", _sub(BC, "seed: 0", "seed: 1e400"), "finite", "seed: 1e400"),
    Case("fractional_seed", _sub(BC, "seed: 0", "seed: 1.5"), "expected an integer",
         "seed: 1.5"),
    Case("negative_seed", _sub(BC, "seed: 0", "seed: -1"), "outside the allowed range",
         "seed: -1"),
    Case("date_seed", _sub(BC, "seed: 0", "seed: 2020-01-01"), "expected an integer",
         "seed: 2020"),
    Case("nan_tolerance", _sub(BC, "function_tolerance: 1.0e-3", "function_tolerance: .nan"),
         "finite", "function_tolerance"),
    Case("string_for_integer", _sub(BC, "    pop_size: 24", "    pop_size: many"),
         "expected an integer", "pop_size: many"),
    Case("bool_for_integer", _sub(BC, "    pop_size: 24", "    pop_size: true"),
         "expected an integer", "pop_size: true"),
    Case("negative_population", _sub(BC, "    pop_size: 24", "    pop_size: -3"),
         "outside the allowed range", "pop_size: -3"),
    Case("very_long_key", BC + "k" * 100_000 + ": 1\n", "YAML syntax error", None),
    Case("long_unknown_key", BC + "k" * 1000 + ": 1\n", "unknown key 'kkkk", "k" * 1000),
    # -- kinds, schema, profiles -------------------------------------------------------------
    Case("kind_is_a_list", _sub(BC, "kind: brand_concepts", "kind: [brand_concepts]"),
         "unknown or missing study kind", "kind: ["),
    Case("kind_typo", _sub(BC, "kind: brand_concepts", "kind: brand_concept"),
         "did you mean 'brand_concepts'", "kind: brand_concept"),
    Case("schema_version_2", _sub(BC, "schema_version: 1", "schema_version: 2"),
         "not one of [1]", "schema_version"),
    Case("profile_is_a_list", BC + "  broken: [1, 2]\n", "a profile must be a mapping",
         "broken:"),
    Case("profiles_is_a_list", _sub(BC, "profiles:\n", "profiles: [fast]\nold_profiles:\n"),
         "expected a mapping of profile names", "profiles: [fast]"),
    Case("profile_unknown_key", BC + "  typo:\n    design:\n      gaa: {pop_size: 4}\n",
         "unknown key 'gaa'", "gaa:"),
    Case("profile_bad_value", BC + "  other:\n    seed: abc\n", "expected an integer",
         "seed: abc"),
    Case("profile_changes_kind", BC + "  other:\n    kind: market_targets\n",
         "cannot change 'kind'", "kind: market_targets"),
    Case("unknown_profile_selected", BC, "unknown profile 'nope'", "profiles:",
         verb=("validate", "--profile", "nope")),
    Case("section_is_a_list", _sub(MT, "market_targets:\n  market:", "market_targets: [1]\n"
                                   "old:\n  market:"), "expected a mapping", None),
    Case("section_is_null", _sub(MT, "market_targets:\n  market: market/autopacific_2013.yaml"
                                 "\n", "market_targets:\n"), "missing required key 'market'",
         "market_targets:"),
    # -- the design section -----------------------------------------------------------------
    Case("bounds_reversed", _design("  bounds:\n    steering_ratio: [20.0, 10.0]\n"),
         "lower < upper", "steering_ratio: [20.0"),
    Case("bounds_unknown_variable", _design("  bounds:\n    steering_ratoi: [10.0, 20.0]\n"),
         "unknown variable 'steering_ratoi' (did you mean 'steering_ratio'?)",
         "steering_ratoi"),
    Case("bounds_three_numbers", _design("  bounds:\n    steering_ratio: [10.0, 15.0, 20.0]\n"),
         "expected [lower, upper]", "steering_ratio: [10.0"),
    Case("bushing_bounds_exclude_one", _design("  bushing_ratio_bounds: [1.5, 4.0]\n"),
         "lower < 1 < upper", "bushing_ratio_bounds"),
    Case("unknown_suspension", _design("  suspensions: {front: double_wishbon}\n"),
         "unknown suspension type 'double_wishbon'", "suspensions:"),
    Case("rear_suspension_in_front", _design("  suspensions: {front: five_link}\n"),
         "is a rear suspension", "suspensions:"),
    Case("middle_axle", _design("  suspensions: {middle: double_wishbone}\n"),
         "unknown key 'middle'", "suspensions:"),
    Case("unknown_axle", _sub(BC, "redesigned_axles: [front]", "redesigned_axles: [centre]"),
         "not allowed", "redesigned_axles"),
    Case("axle_twice", _sub(BC, "redesigned_axles: [front]", "redesigned_axles: [front, "
                            "front]"), "given twice", "redesigned_axles"),
    Case("unknown_movable_point", _design("  movable_points: {front: [nowhere]}\n"),
         "unknown point", "movable_points"),
    Case("packaging_unknown_axle", _design("  packaging: {middle: 5.0}\n"),
         "unknown axle 'middle'", "packaging"),
    Case("free_variable_unknown", _design("  free_variables: [steering_ratio, warp_drive]\n"),
         "'warp_drive' is not allowed", "free_variables: [steering_ratio, warp"),
    Case("missing_vehicle_file", _sub(BC, "vehicle: vehicles/rwd_coupe_reference.yaml",
                                      "vehicle: vehicles/nope.yaml"), "not found",
         "vehicles/nope.yaml"),
    Case("function_tolerance_1e-6_in_profile", BC + "  tight:\n    design:\n      ga:\n"
         "        function_tolerance: 1e-6\n        pop_size: zero\n",
         "expected an integer", "pop_size: zero"),
    # -- brands and the other kinds ------------------------------------------------------------
    Case("unknown_brand", _sub(BC, "brands: [BMW, MINI, Toyota, Lexus, Volvo]",
                               "brands: [BMW, Audi]"), "unknown brand", "brands: [BMW, Audi]"),
    Case("duplicate_brand", _sub(BC, "brands: [BMW, MINI, Toyota, Lexus, Volvo]",
                                 "brands: [BMW, BMW]"), "given twice", "brands: [BMW, BMW]"),
    Case("reference_brand_as_concept", _sub(BC, "brands: [BMW, MINI, Toyota, Lexus, Volvo]",
                                            "brands: [BMW, Reference]"), "unknown brand",
         "brands: [BMW, Reference]"),
    Case("unknown_brand_in_profile", _sub(BC, "brands: [MINI, Lexus]", "brands: [MINI, Kia]"),
         "unknown brand 'Kia'", "brands: [MINI, Kia]"),
    Case("missing_market_file", _sub(BC, "market: market/autopacific_2013.yaml",
                                     "market: market/nope.yaml"), "not found", "market/nope"),
    Case("nul_byte_in_path", _sub(BC, "market: market/autopacific_2013.yaml",
                                  'market: "market/\\0x.yaml"'), "not a usable file path",
         "market:"),
    Case("market_targets_unknown_metric", _sub(MT, "  brands: [BMW", "  reference_metrics: "
                                               "{warp: 1.0}\n  brands: [BMW"),
         "unknown metric 'warp'", "reference_metrics"),
    Case("max_performance_unknown_set", _sub(_text("max_performance.yaml"),
                                             "sets: [Sporty, Comfort]", "sets: [Sportyy]"),
         "unknown weight set", "sets: [Sportyy]"),
    Case("pareto_unknown_metric_pair", _sub(_text("pareto_selection.yaml"),
                                            "  objectives: [metrics, attributes]\n",
                                            "  objectives: [metrics, attributes]\n"
                                            "  metric_pairs: [[yaw_rate_gain, warp]]\n"),
         "unknown metric 'warp'", "metric_pairs"),
    Case("pareto_unknown_brand", _sub(_text("pareto_selection.yaml"),
                                      "brands: [BMW, MINI, Toyota, Lexus, Volvo]",
                                      "brands: [BMW, Audi]"), "unknown brand 'Audi'",
         "brands: [BMW, Audi]"),
    Case("benchmark_metric_not_in_file", _sub(_text("benchmark_match.yaml"),
                                              "  benchmark: vehicles/benchmark_vehicle_a.yaml\n",
                                              "  benchmark: vehicles/benchmark_vehicle_a.yaml\n"
                                              "  metrics: [warp_factor]\n"),
         "unknown metric 'warp_factor'", "metrics: [warp_factor]"),
    Case("doe_unknown_variable", _sub(_text("doe_sensitivity.yaml"),
                                      "  samples: 16384\n", "  samples: 16384\n"
                                      "  variables: [warp_drive]\n"), "not allowed",
         "variables: [warp_drive]"),
    Case("bandwidth_without_source", _sub(_text("bandwidth.yaml"),
                                          "  oem:\n    study: brand_concepts.yaml\n",
                                          "  oem: {}\n"), "give 'run'", "oem: {}"),
    Case("bandwidth_study_of_other_kind", _sub(_text("bandwidth.yaml"),
                                               "    study: brand_concepts.yaml",
                                               "    study: market_targets.yaml"),
         "expected 'brand_concepts'", "study: market_targets.yaml"),
]


def _check_refused(capsys, argv, shown: str, line: int | None, message: str,
                   time_bound: float = TIME_BOUND_S) -> str:
    tracemalloc.start()
    t0 = time.perf_counter()
    try:
        code = main(argv)
    finally:
        seconds = time.perf_counter() - t0
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err
    assert message in err, err
    assert (f"{shown}:{line}:" if line else shown) in err, err
    assert seconds < time_bound
    assert peak / 2**20 < MEMORY_BOUND_MB
    return err


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_hostile_study_is_refused(case, tree, capsys):
    path = tree / f"{case.id}.yaml"
    if isinstance(case.content, bytes):
        path.write_bytes(case.content)
    else:
        path.write_text(case.content, encoding="utf-8")
    _check_refused(capsys, [case.verb[0], str(path), *case.verb[1:]], str(path), case.line(),
                   case.message)


def test_duplicate_key_names_both_lines(tree, capsys):
    path = tree / "dup.yaml"
    path.write_text(_sub(BC, "seed: 0\n", "seed: 0\nseed: 7\n"), encoding="utf-8")
    line = BC.splitlines().index("seed: 0") + 1
    err = _check_refused(capsys, ["validate", str(path)], str(path), line + 1, "duplicate")
    assert f"lines {line} and {line + 1}" in err


def test_referenced_files_are_named_with_their_lines(tree, capsys):
    market = (tree / "market" / "autopacific_2013.yaml").read_text(encoding="utf-8")
    bad_market = tree / "market" / "dup.yaml"
    bad_market.write_text(_sub(market, "reference_brand: Reference\n",
                               "reference_brand: Reference\nreference_brand: BMW\n"))
    study = tree / "bad_market_ref.yaml"
    study.write_text(_sub(BC, "market: market/autopacific_2013.yaml", "market: market/dup.yaml"))
    line = market.splitlines().index("reference_brand: Reference") + 2
    _check_refused(capsys, ["validate", str(study)], str(bad_market), line, "duplicate key")

    vehicle = (tree / "vehicles" / "rwd_coupe_reference.yaml").read_text(encoding="utf-8")
    bad_vehicle = tree / "vehicles" / "bad.yaml"
    bad_vehicle.write_text(_sub(vehicle, "  cg_height: 0.500", "  cg_height: abc"))
    study.write_text(_sub(BC, "vehicles/rwd_coupe_reference.yaml", "vehicles/bad.yaml"))
    line = next(i for i, ln in enumerate(bad_vehicle.read_text().splitlines(), 1)
                if "cg_height: abc" in ln)
    _check_refused(capsys, ["validate", str(study)], str(bad_vehicle), line,
                   "expected a number")
    _check_refused(capsys, ["metrics", str(bad_vehicle)], str(bad_vehicle), line,
                   "expected a number")


def test_numbers_without_a_dot_are_numbers(tree, capsys):
    path = tree / "exponent.yaml"
    path.write_text(_sub(BC, "function_tolerance: 1.0e-3", "function_tolerance: 1e-6"))
    assert main(["validate", str(path)]) == 0, capsys.readouterr().err
    from mdo_handling.study import load_study

    assert load_study(path).data["design"]["ga"]["function_tolerance"] == 1e-6


def test_files_that_are_not_files(tree, capsys):
    _check_refused(capsys, ["validate", str(tree / "nope.yaml")], str(tree / "nope.yaml"),
                   None, "cannot read file")
    _check_refused(capsys, ["validate", str(tree / "market")], str(tree / "market"), None,
                   "not a regular file")


def test_file_over_the_size_limit_is_refused_unread(tree, capsys):
    from mdo_handling.documents import LIMITS

    path = tree / "huge.yaml"
    with path.open("wb") as fh:  # sparse: the size is checked before anything is read
        fh.truncate(LIMITS.max_bytes + 1)
    _check_refused(capsys, ["validate", str(path)], str(path), None, "larger than the limit")


@pytest.mark.parametrize("case", [c for c in CASES if c.id in (
    "bounds_reversed", "unknown_brand", "profile_unknown_key", "duplicate_key",
    "unknown_suspension", "billion_laughs")], ids=lambda c: c.id)
def test_run_refuses_before_creating_its_folder(case, tree, capsys):
    path = tree / f"run_{case.id}.yaml"
    path.write_text(case.content, encoding="utf-8")
    out = tree / f"out_{case.id}"
    _check_refused(capsys, ["run", str(path), "--out", str(out), "-q"], str(path),
                   case.line(), case.message)
    assert not out.exists()


def test_bad_seed_on_the_command_line(tree, capsys):
    out = tree / "out_seed"
    _check_refused(capsys, ["run", str(tree / "market_targets.yaml"), "--out", str(out),
                            "--seed", "-1"], "--seed", None, "outside the allowed range")
    assert not out.exists()


def test_output_arguments(tree, capsys):
    a_file = tree / "a_file.txt"
    a_file.write_text("x")
    study = str(tree / "market_targets.yaml")
    _check_refused(capsys, ["run", study, "--out", ""], "''", None, "empty --out")
    _check_refused(capsys, ["run", study, "--out", str(a_file)], str(a_file), None,
                   "not a folder")
    _check_refused(capsys, ["schema", "--out", str(tree)], str(tree), None,
                   "not a folder")
    _check_refused(capsys, ["step-steer", str(tree / "vehicles" / "rwd_coupe_reference.yaml"),
                            "--out", str(a_file)], str(a_file), None, "give a folder")


def test_report_of_a_corrupt_run_folder(tree, capsys):
    out = tree / "corrupt_run"
    assert main(["run", str(tree / "market_targets.yaml"), "--out", str(out), "-q"]) == 0
    (out / "results.json").write_text('{"brands": {NaN')
    _check_refused(capsys, ["report", str(out)], str(out / "results.json"), None,
                   "not valid JSON")
    (out / "study.expanded.yaml").write_bytes(b"kind: \xff")
    _check_refused(capsys, ["report", str(out)], str(out / "study.expanded.yaml"), 1,
                   "not UTF-8")


def test_market_verb_refuses_a_parser_bomb(tree, capsys):
    path = tree / "market" / "bomb.yaml"
    path.write_text(_billion_laughs())
    _check_refused(capsys, ["market", str(path)], str(path), None, "aliases expand")



VEHICLE = _text("vehicles/rwd_coupe_reference.yaml")


def _in_millimetres(text: str) -> str:
    for key in ("wheelbase", "track_width", "vehicle_width", "vehicle_height",
                "cg_to_front_axle", "cg_to_rear_axle", "sprung_cg_to_front_axle",
                "sprung_cg_to_rear_axle", "cg_height", "sprung_cg_height",
                "unsprung_cg_height_front", "unsprung_cg_height_rear"):
        line = next(ln for ln in text.splitlines() if ln.startswith(f"  {key}:"))
        value = float(line.split(":")[1].split("#")[0])
        text = text.replace(line, f"  {key}: {value * 1000:g}")
    return text


VEHICLE_CASES = [
    ("cg_500_m", _sub(VEHICLE, "  cg_height: 0.500", "  cg_height: 500.0"), "cg_height: 500",
     "refused (a wrong unit?)"),
    ("lengths_in_mm", _in_millimetres(VEHICLE), "wheelbase: 2706", "plausible range [1.8, 4]"),
    ("kingpin_90_deg", _sub(VEHICLE, "kingpin_inclination: 12.39", "kingpin_inclination: 90"),
     "kingpin_inclination: 90", "refused"),
    ("speed_5000_kmh", _sub(VEHICLE, "  speed: 80", "  speed: 5000"), "speed: 5000",
     "refused"),
    ("steering_ratio_1e300", _sub(VEHICLE, "steering_ratio: 16.4", "steering_ratio: 1e300"),
     "steering_ratio: 1e300", "refused"),
    ("tips_over_before_0.4_g", _sub(VEHICLE, "  cg_height: 0.500", "  cg_height: 1.900"),
     "cg_height: 1.900", "static stability factor"),
]


@pytest.mark.parametrize("case", VEHICLE_CASES, ids=[c[0] for c in VEHICLE_CASES])
def test_implausible_vehicle_is_refused(case, tree, capsys):
    name, text, marker, message = case
    path = tree / "vehicles" / f"{name}.yaml"
    path.write_text(text, encoding="utf-8")
    line = next(i for i, ln in enumerate(text.splitlines(), 1) if marker in ln)
    _check_refused(capsys, ["metrics", str(path)], str(path), line, message)


def test_implausible_but_possible_vehicle_is_warned_about(tree, capsys):
    text = _sub(VEHICLE, "  steering_ratio: 16.4", "  steering_ratio: 32.0")
    path = tree / "vehicles" / "slow_steering.yaml"
    path.write_text(text, encoding="utf-8")
    assert main(["metrics", str(path), "--json"]) == 0
    line = next(i for i, ln in enumerate(text.splitlines(), 1) if "steering_ratio: 32" in ln)
    assert f"warning: {path}:{line}: subsystem.steering_ratio: steering_ratio = 32 is " \
        "outside the plausible range" in capsys.readouterr().err


def test_infeasible_vehicle_names_the_file_and_the_key(tree, capsys):
    text = _sub(VEHICLE, "  roll_stiffness_total: 1641", "  roll_stiffness_total: 100")
    path = tree / "vehicles" / "soft_roll.yaml"
    path.write_text(text, encoding="utf-8")
    err = _check_refused(capsys, ["metrics", str(path)], str(path), None,
                         f"{path}: infeasible design:", time_bound=600.0)  # runs the model
    assert "Error calling compute()" not in err and "<class" not in err
