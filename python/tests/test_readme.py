"""The README's Python quick start runs and prints what the README says."""

from __future__ import annotations

import contextlib
import io

from conftest import REPO


def _block_after(text: str, marker: str, fence: str) -> str:
    start = text.index(marker)
    open_ = text.index(fence, start) + len(fence)
    return text[open_ : text.index("```", open_)]


def test_the_quick_start_prints_what_the_readme_says() -> None:
    readme = (REPO / "README.md").read_text()
    code = _block_after(readme, "## Python (`python/`)", "```python\n")
    expected = _block_after(readme, "prints (`python/tests/test_readme.py` runs it)", "```text\n")
    assert len(code.strip().splitlines()) == 5
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md", "exec"), {})
    assert out.getvalue() == expected
