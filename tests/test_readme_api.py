"""The README's Python API example runs as printed (paths under a temporary folder)."""

from __future__ import annotations

import os
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_readme_python_example_runs(tmp_path, capsys):
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Python API", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, flags=re.S).group(1)
    code = code.replace('"runs/', f'"{tmp_path}/')
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        namespace: dict = {}
        exec(compile(code, "README.md", "exec"), namespace)
    finally:
        os.chdir(cwd)
    out = capsys.readouterr().out
    assert "'units': 'deg/G'" in out
    assert "different seeds: 0 (A) and 1 (B)\n" in out
    assert "38 subsystem variables" in out
    assert namespace["study"].kind == "market_targets"
    assert (tmp_path / "market_a" / "report.html").is_file()
    assert (tmp_path / "my_brand_concepts.yaml").read_text().startswith("# mdo-handling")
