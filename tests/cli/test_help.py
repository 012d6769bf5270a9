"""Every subcommand's ``--help``: each option has a help text, each subcommand an example that parses."""

from __future__ import annotations

import argparse
import shlex

import pytest

from lieshape.cli.main import _subparsers, build_parser


def _leaves():
    """(name, parser) of every subcommand that runs something (``affine interpolate``, not ``affine``)."""
    out = []
    for p in _subparsers(build_parser()):
        if not any(isinstance(a, argparse._SubParsersAction) for a in p._actions):
            out.append((p.prog, p))
    return out


LEAVES = _leaves()


def test_every_subcommand_is_walked():
    names = {name.removeprefix("lieshape ") for name, _ in LEAVES}
    assert {"interpolate", "morph", "deform", "transfer", "render", "gui", "bench", "compare"} <= names
    assert {"affine interpolate", "affine spline", "batch transfer", "batch deform"} <= names


@pytest.mark.parametrize("name,parser", LEAVES, ids=[n for n, _ in LEAVES])
def test_every_option_and_argument_has_help(name, parser):
    missing = [
        a.option_strings[0] if a.option_strings else a.dest
        for a in parser._actions
        if a.help is not argparse.SUPPRESS and not (a.help or "").strip()
    ]
    assert not missing, f"{name}: no help text for {missing}"


@pytest.mark.parametrize("name,parser", LEAVES, ids=[n for n, _ in LEAVES])
def test_every_subcommand_has_an_example_that_parses(name, parser):
    epilog = (parser.epilog or "").replace("\\\n", " ")  # continuation lines
    lines = [line.strip() for line in epilog.splitlines() if line.strip().startswith("lieshape ")]
    assert lines, f"{name}: no example in its help"
    words = name.split()[1:]
    for line in lines:
        argv = shlex.split(line.split("  #")[0])[1:]
        assert argv[: len(words)] == words, f"{name}: the example runs {argv[: len(words)]}"
        args = build_parser().parse_args(argv)  # exits (SystemExit) when the example does not parse
        assert callable(args.func)
    assert "example" in parser.format_help()


def test_defaults_are_shown():
    helps = {name: p.format_help() for name, p in LEAVES}
    assert "(default: 0 1, or the first and last keyframe times)" in " ".join(helps["lieshape interpolate"].split())
    assert "(default lie-adaptive)" in " ".join(helps["lieshape interpolate"].split())
    assert "(default: 8080)" in " ".join(helps["lieshape gui"].split()) or "default 8080" in helps["lieshape gui"]
    for name, text in helps.items():
        assert "(default: None)" not in text and "(default: False)" not in text, name


def test_method_help_comes_from_the_registry():
    from lieshape.registry import MESH_INTERPOLATION, RECONSTRUCTION

    text = "".join(dict(LEAVES)["lieshape interpolate"].format_help().split())  # wrapped at spaces and hyphens
    for registry in (MESH_INTERPOLATION, RECONSTRUCTION):
        for method, description in registry.items():
            assert "".join(f"{method}: {description}".split()) in text
