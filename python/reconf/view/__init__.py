"""reconf.view: a live page of a running reconfd (docs/deployment.md,
"The live page"). `python -m reconf.view --lcm-url URL [--port PORT]
[--scenario FILE]` listens to reconfd's LCM channels and serves the page on
http://127.0.0.1:PORT/."""
from .state import SILENCE_S, ViewState, weighted_quartiles
from .server import make_server

__all__ = ["ViewState", "make_server", "weighted_quartiles", "SILENCE_S"]
