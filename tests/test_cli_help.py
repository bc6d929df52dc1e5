"""Every command's --help: what it does, each option's default, and one example that the
parser takes as written; plain text, no reST markup."""

import argparse
import shlex

import pytest

from wooedtw.cli import _parser

PARSER = _parser()
COMMANDS = next(a for a in PARSER._actions
                if isinstance(a, argparse._SubParsersAction)).choices


def test_the_top_help_is_plain_text_with_an_example():
    text = PARSER.format_help()
    assert "`" not in text
    assert "example:\n  wooedtw synth" in text


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_command_has_an_example_that_parses(name):
    sp = COMMANDS[name]
    text = sp.format_help()
    assert "`" not in text, name
    assert sp.description, name
    example = text.split("example:\n", 1)[1].strip()
    words = shlex.split(example)
    assert words[:2] == ["wooedtw", name]
    PARSER.parse_args(words[1:])  # exits (SystemExit) on a word the parser refuses


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_argument_is_explained_and_its_default_shown(name):
    sp = COMMANDS[name]
    formatter = sp._get_formatter()
    for action in sp._actions:
        if isinstance(action, argparse._HelpAction):
            continue
        assert action.help, (name, action.dest)
        d = action.default
        if action.option_strings and d is not None and d is not False and not (
                isinstance(d, list | str) and not d):
            assert "default" in formatter._get_help_string(action), (name, action.dest)
