"""docs/tutorial.md runs: its Python blocks, in order, in one namespace, in an empty folder."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def blocks(page: Path) -> list[str]:
    return re.findall(r"^```python\n(.*?)^```$", page.read_text(), flags=re.M | re.S)


def test_the_tutorial_runs_top_to_bottom(tmp_path, monkeypatch, capsys):
    code = blocks(ROOT / "docs/tutorial.md")
    assert len(code) >= 8
    monkeypatch.chdir(tmp_path)
    namespace = {}
    for i, block in enumerate(code):
        exec(compile(block, f"docs/tutorial.md, block {i + 1}", "exec"), namespace)
    out = capsys.readouterr().out
    assert "finished 100 steps" in out and "domain.nx" in out
    assert namespace["record"]["counts"]["finished"] == 3
    assert (tmp_path / "renders/tutorial/run.xdmf").exists()
    assert namespace["report"].exists() and "True True" in out
    # alpha(t) from the dataset, its axes labelled with units by xarray
    assert "simulation time [time] | alpha, from the vertical [degree]" in " ".join(out.split())  # xarray wraps a label
    assert (tmp_path / "renders/tutorial/alpha.png").stat().st_size > 5000
