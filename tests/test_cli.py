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


def test_every_command_describes_itself_and_each_of_its_options() -> None:
    parsers = _all_parsers(build_parser())
    assert len(parsers) >= 15, "the walk should reach every group and command"
    for parser in parsers:
        assert parser.description, f"{parser.prog}: no description in its --help"
        text = " ".join(parser.format_help().split())
        for action in parser._actions:
            if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
                continue
            name = action.option_strings[0] if action.option_strings else action.dest
            assert action.help, f"{parser.prog} {name}: no help text"
            assert " ".join(action.help.replace("%%", "%").split()) in text, f"{parser.prog} {name}"


def test_top_level_help_lists_the_groups(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    for group in ("train", "eval", "demo", "ship", "export"):
        assert group in out
    assert "0 % visibility" in out
