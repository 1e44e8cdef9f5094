"""The Python examples of README.md and docs/python.md run as written, and print what
the README's comments say."""

import contextlib
import io
import re

from conftest import REPO


def python_blocks(markdown_path, heading):
    text = markdown_path.read_text()
    section = text.split(heading, 1)[1]
    return re.findall(r"```python\n(.*?)```", section, re.S)


def run(code):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "<example>", "exec"), {})
    return out.getvalue().splitlines()


def test_readme_example():
    (code,) = python_blocks(REPO / "README.md", "## Python")[:1]
    lines = run(code)
    # the comments of the README: `# True` after the point, `# stick-slip+bit-bounce` last
    assert lines[0] == "True"
    assert lines[-1] == "stick-slip+bit-bounce"


def test_docs_python_example():
    (code,) = python_blocks(REPO / "docs" / "python.md", "## Example")[:1]
    assert run(code)


def test_docs_python_map_example():
    (code,) = python_blocks(REPO / "docs" / "python.md", "## Nonlinear maps and sweeps")[:1]
    lines = run(code)
    assert lines[1].startswith("(2, 3)")
