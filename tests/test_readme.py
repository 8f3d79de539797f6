"""The README's Python blocks run as they are written, and the public face holds."""

import re
from pathlib import Path

import pytest

import hydromj

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.DOTALL)


def test_the_readme_has_python_blocks():
    assert len(BLOCKS) >= 2


@pytest.mark.parametrize("code", BLOCKS, ids=[f"block{k}" for k in range(len(BLOCKS))])
def test_readme_python_block_runs_as_written(code, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    exec(compile(code, str(README), "exec"), {"__name__": "__readme__"})
    assert capsys.readouterr().out.strip()  # each block prints what it found


def test_import_hydromj_gives_the_user_nouns():
    for name in hydromj.__all__:
        assert getattr(hydromj, name) is not None, name
    assert sorted(hydromj.__all__) == sorted(["__version__", *hydromj._EXPORTS])
    with pytest.raises(AttributeError, match="no attribute 'Nonsense'"):
        _ = hydromj.Nonsense
