"""The generated Python LCM types (package `tandem`) and the LCM URL.

The types come from PYTHONPATH when it has them (the build's lcmtypes/python, as the tests set);
otherwise lcm-gen makes them from lcmtypes/*.lcm into a temporary folder, so the tools work
without a build and never with types older than the .lcm files.
"""
import atexit
import glob
import importlib
import os
import shutil
import subprocess
import sys
import tempfile

import lcm

from tandem_tools.launch import ROOT
from tandem_tools.errors import InputError


def _generate():
    lcm_gen = shutil.which("lcm-gen") or os.path.join(lcm.LCM_BIN_DIR, "lcm-gen")
    out = tempfile.mkdtemp(prefix="tandem-lcmtypes-")
    atexit.register(shutil.rmtree, out, True)
    sources = sorted(glob.glob(os.path.join(ROOT, "lcmtypes", "*.lcm")))
    subprocess.run([lcm_gen, "-p", "--ppath", out, *sources], check=True,
                   stdout=subprocess.DEVNULL)
    return out


def _load():
    try:
        package = importlib.import_module("tandem")
        if hasattr(package, "goal_t"):
            return package
    except ImportError:
        pass
    sys.modules.pop("tandem", None)
    sys.path.insert(0, _generate())
    return importlib.import_module("tandem")


msgs = _load()

# Every top-level message type by its 8-byte packed fingerprint (the first bytes on the wire).
TYPES = {t._get_packed_fingerprint(): t for t in
         (getattr(msgs, name) for name in dir(msgs) if name.endswith("_t"))}


def decode(data):
    """The message in data, or None when no Tandem type has its fingerprint or the bytes are not
    exactly one encoded message (truncated, trailing bytes, garbage)."""
    message_type = TYPES.get(bytes(data[:8]))
    if message_type is None:
        return None
    try:
        message = message_type.decode(data)
        return message if message.encode() == bytes(data) else None
    except Exception:  # the generated decoders raise struct.error, ValueError, UnicodeError, ...
        return None


def lcm_url(url):
    """The URL to use: --url, else $TANDEM_LCM_URL; never LCM's default (the host's multicast)."""
    url = url or os.environ.get("TANDEM_LCM_URL")
    if not url:
        raise InputError("no LCM URL: pass --url URL or set TANDEM_LCM_URL (tools/netns-run sets "
                         "it); LCM's default, multicast on the host network, is never used")
    return url

