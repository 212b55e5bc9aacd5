"""The command line's own help: every group and command renders it."""

from __future__ import annotations

import argparse

import pytest

from resnav.cli import build_parser, main


def _all_parsers(parser: argparse.ArgumentParser) -> list[argparse.ArgumentParser]:
    """The parser and every subparser below it, depth first."""
    found = [parser]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for child in action.choices.values():
                found.extend(_all_parsers(child))
    return found


def test_every_parser_renders_its_help() -> None:
    parsers = _all_parsers(build_parser())
    assert len(parsers) >= 15, "the walk should reach every group and command"
    for parser in parsers:
        text = parser.format_help()
        assert parser.prog in text


def test_top_level_help_lists_the_groups(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    for group in ("train", "eval", "demo", "ship", "export"):
        assert group in out
    assert "0 % visibility" in out
