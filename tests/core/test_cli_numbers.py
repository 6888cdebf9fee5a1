"""Issue 23 item 7: the command line's numbers are ASCII digits. Python's int() and float()
read '٤', '１６' and '1_0'; `render` and `distributed` refuse them alike, naming the option."""
from __future__ import annotations

from pathlib import Path

import pytest

from core.cli.main import main
from core.cli.render import decimal_number, memory_size, whole_number

ROOT = Path(__file__).resolve().parents[2]
SCENE = "scenes/three_spheres.json"


@pytest.mark.parametrize("text", ["٤", "１６", "1_0", "1e3", "4.0", "", " ", "0x10", "四"])
def test_whole_numbers_are_ascii_digits_only(text):
    with pytest.raises(Exception, match="is not a whole number"):
        whole_number(text)


@pytest.mark.parametrize("text", ["٠.٥", "0.1_0", "1_0", "0x1p-3", "", "½", "1.0e"])
def test_decimal_numbers_are_ascii_only(text):
    with pytest.raises(Exception, match="is not a number"):
        decimal_number(text)


def test_ordinary_numbers_still_read():
    assert whole_number("16") == 16 and whole_number("-1") == -1
    assert decimal_number("0.05") == 0.05 and decimal_number("1e-3") == 1e-3
    assert decimal_number(".5") == 0.5
    assert str(decimal_number("nan")) == "nan"       # each option's own check refuses it
    assert memory_size("512M") == 512 * 2**20


@pytest.mark.parametrize("text", ["٤G", "１G"])
def test_memory_sizes_are_ascii_digits_only(text):
    with pytest.raises(Exception, match="is not a size"):
        memory_size(text)


@pytest.mark.parametrize("argv", [
    ["render", SCENE, "-o", "x.png", "--samples", "٤"],
    ["render", SCENE, "-o", "x.png", "--width", "1_0"],
    ["render", SCENE, "-o", "x.png", "--adaptive", "٠.٥"],
    ["distributed", SCENE, "--tiles", "2x1", "--in-process", "-o", "x.png", "--samples", "٤"],
    ["distributed", SCENE, "--tiles", "2x1", "--in-process", "-o", "x.png", "--height", "1_0"],
    ["distributed", SCENE, "--tile-size", "١٦", "--in-process", "-o", "x.png"],
    ["distributed", SCENE, "--tiles", "2x1", "--in-process", "-o", "x.png", "--timeout", "1_0"],
    ["distributed", "--frames", "b*", "--frame", "٣", "--in-process", "-o", "x.png"],
])
def test_both_commands_refuse_them_naming_the_option(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv = [str(ROOT / a) if a == SCENE else a for a in argv]
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    bad = next(i for i, a in enumerate(argv) if not a.isascii() or a == "1_0")
    assert f"argument {argv[bad - 1]}" in err
    assert "digits 0-9" in err and "Traceback" not in err
    assert not list(tmp_path.iterdir())
