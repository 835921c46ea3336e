import os

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")  # highway-env renders black frames under "dummy"
os.environ.setdefault("MPLBACKEND", "Agg")

import envs  # noqa: E402,F401  (registers the environments)
