"""docs/python.md's worked example, extracted from the page and run from the repository
root: the page cannot drift from the package."""

import os
import re

import pytest

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def test_the_worked_example_runs(monkeypatch):
    pytest.importorskip("mitsuba")
    with open(os.path.join(REPO, "docs", "python.md"), encoding="utf-8") as f:
        blocks = re.findall(r"```python\n(.*?)```", f.read(), flags=re.S)
    assert len(blocks) == 1, "docs/python.md should hold one python block, the example"
    monkeypatch.chdir(REPO)
    exec(compile(blocks[0], "docs/python.md", "exec"), {})
