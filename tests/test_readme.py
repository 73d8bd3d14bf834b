"""The README's Python examples run as written, and its first lines give the two set-up commands."""

import itertools
import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_starts_with_the_two_commands():
    text = README.read_text(encoding="utf-8")
    block = re.search(r"```bash\n(.*?)```", text, re.S)
    assert block is not None
    lines = [x for x in block.group(1).splitlines() if x.strip()]
    assert lines == [
        "python -m pip install . && tractive demo",
        'python -m pip install -e ".[test]" && python -m pytest -q',
    ]
    assert text.index("```bash") < 200


def test_readme_python_examples_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    text = README.read_text(encoding="utf-8")
    for code in re.findall(r"```python\n(.*?)```", text, re.S):
        exec(compile(code, str(README), "exec"), {"__name__": "readme"})
    assert (tmp_path / "profile.png").exists() and (tmp_path / "forces.png").exists()


def test_readme_shell_examples_run(tmp_path, monkeypatch, capsys):
    """Every ``tractive ...`` line of the README's shell examples runs and exits 0 (lines that
    name the reader's own files, ``my-...``, are left out)."""
    import shlex

    import pytest

    from tractive.cli import main

    monkeypatch.chdir(tmp_path)
    text = README.read_text(encoding="utf-8")
    lines = [
        ln.split("#")[0].strip()
        for block in re.findall(r"```bash\n(.*?)```", text, re.S)
        for ln in block.splitlines()
    ]
    commands = [ln for ln in lines if ln.startswith("tractive ") and "my-" not in ln]
    assert len(commands) >= 15
    for cmd in commands:
        with pytest.raises(SystemExit) as info:
            main(shlex.split(cmd)[1:])
        assert info.value.code in (0, None), (cmd, capsys.readouterr().err)


def test_readme_error_examples_are_what_the_command_prints(capsys):
    """The `$ tractive ...` lines of the README's text blocks print the error line shown below
    them, with exit code 2."""
    import shlex

    import pytest

    from tractive.cli import main

    text = README.read_text(encoding="utf-8")
    pairs = []
    for block in re.findall(r"```text\n(.*?)```", text, re.S):
        lines = block.splitlines()
        pairs += [(a[2:], b) for a, b in itertools.pairwise(lines) if a.startswith("$ ")]
    assert len(pairs) >= 2
    for cmd, expected in pairs:
        with pytest.raises(SystemExit) as info:
            main(shlex.split(cmd)[1:])
        assert info.value.code == 2
        assert capsys.readouterr().err.strip() == expected
