"""Large legitimate inputs: what keeps their validation linear (issue 18, bounded parsing).

No timings are asserted (the machine is shared; ``benchmarks/bench_parse.py`` measures
them). These tests check the mechanisms instead: each referenced file is read once however
many profiles a study has, a subtree a profile does not change is validated once and its
problems are still reported, and messages about a long list of names stay short.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from mdo_handling import documents
from mdo_handling.documents import read_yaml
from mdo_handling.schema import StudyError
from mdo_handling.study import load_study

STUDIES = Path(__file__).resolve().parents[1] / "studies"


@pytest.fixture()
def tree(tmp_path) -> Path:
    """A private copy of studies/ (without run folders)."""
    root = tmp_path / "studies"
    shutil.copytree(STUDIES, root, ignore=shutil.ignore_patterns("*_out", "runs"))
    return root


def _with_profiles(tree: Path, count: int, extra: str = "") -> Path:
    text = (tree / "brand_concepts.yaml").read_text(encoding="utf-8")
    block = "  p{i}:\n    seed: {i}\n    design:\n      ga: {{pop_size: 8}}\n"
    path = tree / "many_profiles.yaml"
    path.write_text(text + "".join(block.format(i=i) for i in range(count)) + extra,
                    encoding="utf-8")
    return path


def test_referenced_files_are_read_once_for_every_profile(tree, monkeypatch):
    """A study of 40 profiles reads its vehicle, market and published files once each."""
    path = _with_profiles(tree, 40)
    reads: list[str] = []
    real = documents.read_yaml

    def counting(file, limits=None):
        reads.append(Path(file).name)
        return real(file, limits)

    monkeypatch.setattr(documents, "read_yaml", counting)
    study = load_study(path, profile="p7")
    assert study.seed == 7 and study.data["design"]["ga"]["pop_size"] == 8
    assert sorted(reads) == sorted({"rwd_coupe_reference.yaml", "autopacific_2013.yaml",
                                    "hazare2014_table9.yaml"}), reads
    # outside load_study nothing is cached: a changed file is read again
    reads.clear()
    load_study(path)
    assert len(reads) == 3


def test_problem_of_a_shared_subtree_is_reported_once_with_its_line(tree):
    """A bad value outside every profile's overrides is validated once, reported once."""
    path = _with_profiles(tree, 30)
    text = path.read_text(encoding="utf-8").replace("    max_iter: 15\n",
                                                     "    max_iter: -3\n", 1)
    path.write_text(text, encoding="utf-8")
    line = text.splitlines().index("    max_iter: -3") + 1
    with pytest.raises(StudyError) as err:
        load_study(path)
    found = [p for p in err.value.problems if p.key == "design.atc.max_iter"]
    assert len(found) == 1 and found[0].line == line, err.value.problems


def test_problem_inside_one_of_many_profiles_is_named_at_its_line(tree):
    path = _with_profiles(tree, 30, "  broken:\n    design:\n      ga: {pop_size: -1}\n")
    line = path.read_text(encoding="utf-8").splitlines().index(
        "      ga: {pop_size: -1}") + 1
    with pytest.raises(StudyError) as err:
        load_study(path)
    assert [(p.key, p.line) for p in err.value.problems] == [("design.ga.pop_size", line)]


def test_unknown_brand_among_thousands_lists_a_few(tree):
    """A market file of 3000 brands: the unknown brand's message lists 20 and the count."""
    market = tree / "market" / "big_market.yaml"
    brands = "".join(f"  Brand{i}: {{sporty: 4.1, fun_to_drive: 4.6, comfort: 3.6, "
                     f"safety: 4.4}}\n" for i in range(3000))
    market.write_text("schema_version: 1\nkind: market_data\nreference_brand: Reference\n"
                      "attributes: [sporty, fun_to_drive, comfort, safety]\nratings:\n"
                      + brands + "  Reference: {sporty: 3.9, fun_to_drive: 4.2, "
                      "comfort: 3.6, safety: 4.0}\n", encoding="utf-8")
    listed = ", ".join(f"Brand{i}" for i in range(0, 3000, 2))
    study = tree / "big_targets.yaml"
    study.write_text("schema_version: 1\nkind: market_targets\nmarket_targets:\n"
                     "  market: market/big_market.yaml\n"
                     f"  brands: [{listed}, Brand77777]\n", encoding="utf-8")
    with pytest.raises(StudyError) as err:
        load_study(study)
    (problem,) = err.value.problems
    assert problem.line == 5 and problem.key == "market_targets.brands[1500]"
    assert "unknown brand 'Brand77777'" in problem.message
    assert "Brand19, ... (2981 more)" in problem.message
    assert len(problem.message) < 400


def test_repeated_plain_scalars_keep_their_types(tmp_path):
    """Each distinct plain text is resolved once per file; quoted ones stay text."""
    path = tmp_path / "values.yaml"
    path.write_text("a: [1e-6, 1e-6, '1e-6', yes, yes, '12', 12, 12, null, ~, 2024-01-02]\n"
                    "b: {x: 1e-6, y: '1e-6', z: 12}\n", encoding="utf-8")
    data, lines = read_yaml(path)
    a = data["a"]
    assert a[:3] == [1e-6, 1e-6, "1e-6"] and isinstance(a[2], str)
    assert a[3:5] == [True, True] and a[5] == "12" and a[6:8] == [12, 12]
    assert a[8] is None and a[9] is None and str(a[10]) == "2024-01-02"
    assert data["b"] == {"x": 1e-6, "y": "1e-6", "z": 12}
    assert lines[("b", "z")] == 2 and lines[("a", 10)] == 1


def test_duplicate_key_after_a_merge_and_a_nested_value(tmp_path):
    """A merged key may be given explicitly; a key given twice is refused with both lines."""
    path = tmp_path / "merge.yaml"
    path.write_text("base: &b {x: 1, y: 2}\nuse:\n  <<: *b\n  x: 3\n", encoding="utf-8")
    data, _ = read_yaml(path)
    assert data["use"] == {"x": 3, "y": 2}
    path.write_text("a:\n  x: 1\nb: 2\na: 3\n", encoding="utf-8")
    with pytest.raises(StudyError, match=r"duplicate key 'a' \(lines 1 and 4\)"):
        read_yaml(path)
