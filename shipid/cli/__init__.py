"""The command line: ``shipid fit | predict | compare | capability | run | demo``.  Thin: it parses,
calls the library, prints and writes.  User mistakes exit with status 2 and write nothing."""
from shipid.cli.main import main

__all__ = ["main"]
