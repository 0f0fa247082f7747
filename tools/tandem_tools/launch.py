"""Starts a tool's main() with the third-party packages it needs (standard library only here).

A tool run by a Python without numpy, lcm, ... is re-run with the repository's .venv (made by
scripts/setup.sh --tools), so that `tools/tandem-goal ...` works without activating it. Bad input
(InputError) ends the tool with its message and exit status 2.
"""
import argparse
import importlib
import os
import sys

from tandem_tools.errors import InputError

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def run(module):
    name = os.path.basename(sys.argv[0])
    try:
        main = importlib.import_module(module).main
    except ModuleNotFoundError as e:
        if e.name.split(".")[0] == "tandem_tools":
            raise
        venv_python = os.path.join(ROOT, ".venv", "bin", "python")
        # Once only: a .venv that lacks the package too must not loop.
        if os.access(venv_python, os.X_OK) and "TANDEM_TOOLS_IN_VENV" not in os.environ:
            os.environ["TANDEM_TOOLS_IN_VENV"] = "1"
            os.execv(venv_python, [venv_python, *sys.argv])
        sys.exit(f"{name}: Python package '{e.name}' missing: run scripts/setup.sh --tools "
                 "(it makes .venv)")
    try:
        sys.exit(main())
    except InputError as e:
        print(f"{name}: {e}", file=sys.stderr)
        sys.exit(2)


def argument_parser(prog, doc):
    """A tool's parser: its docstring's first line as the description, the rest after the
    options."""
    return argparse.ArgumentParser(prog=prog, description=doc.split("\n")[0],
                                   formatter_class=argparse.RawDescriptionHelpFormatter,
                                   epilog=doc.split("\n", 2)[2])
