# Documentation site: `pip install -c constraints.txt -e ".[docs]"`, then `mkdocs serve` or
# `mkdocs build --strict` (into site/). The home, env, baselines and command-line pages are
# generated at build time by the hook docs/gen_pages.py from README.md, the env docstrings,
# the baselines registry and the scripts' --help; the env frames are docs/img/*.png
# (made by docs/render_frames.py).
site_name: chassis-gym
site_description: >-
  Gymnasium environments for vehicle and mechatronic chassis control, with the studies'
  controllers as baselines
docs_dir: docs
site_dir: site
strict: true

exclude_docs: |
  *.py
  __pycache__/
  img/frames.json

hooks:
  - docs/gen_pages.py

# `mkdocs serve` rebuilds when the sources of the generated pages change.
watch:
  - README.md
  - envs
  - baselines
  - train.py
  - evaluate.py

nav:
  - Home: index.md
  - Environments:
      - Traction-v0: envs/Traction-v0.md
      - MinimumTime-v0: envs/MinimumTime-v0.md
      - TireWorkload-v0: envs/TireWorkload-v0.md
      - StickSlip-v0: envs/StickSlip-v0.md
      - PreviewSuspension-v0: envs/PreviewSuspension-v0.md
      - Cornering-v0: envs/Cornering-v0.md
  - Baselines: baselines.md
  - Command line: cli.md
  - Design: design.md
  - Adding an environment: adding_an_env.md
  - Leaderboard: leaderboard.md
  - Results: results.md
  - Calibration: calibration.md
  - References: references.md

theme:
  name: material
  font: false  # system fonts: the site loads nothing from outside
  features:
    - navigation.sections
    - navigation.top
    - navigation.footer
    - content.code.copy
    - search.highlight
  palette:
    - media: "(prefers-color-scheme: light)"
      scheme: default
      primary: indigo
      toggle:
        icon: material/weather-night
        name: Dark mode
    - media: "(prefers-color-scheme: dark)"
      scheme: slate
      primary: indigo
      toggle:
        icon: material/weather-sunny
        name: Light mode

markdown_extensions:
  - tables
  - admonition
  - attr_list
  - md_in_html
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.details

plugins:
  - search

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
