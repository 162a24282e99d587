"""The Python blocks of docs/own-controller.md run, in order, in one namespace."""

from __future__ import annotations

import contextlib
import io
import re

from conftest import REPO


def test_the_own_controller_page_runs() -> None:
    page = (REPO / "docs" / "own-controller.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", page, flags=re.S)
    assert len(blocks) == 2
    namespace: dict[str, object] = {}
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        for i, code in enumerate(blocks):
            exec(compile(code, f"docs/own-controller.md, block {i + 1}", "exec"), namespace)
    lines = out.getvalue().splitlines()
    assert lines[0] == "py-pi 29.922"
    assert "('wet', 'py-pi', 2)" in lines[1] and "('dry', 'gs', None)" in lines[1]
    assert "('wet', 'py-none', None)" in lines[1]
    assert lines[2] == "['gs', 'py-pi', 'oracle', 'none']"
    assert lines[3] == "True"
