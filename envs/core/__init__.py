"""Physics only: pure, batched numpy functions (leading axis = environment). No gymnasium.

Sub-packages by subject: `tires`, `vehicles`, `roads`, `plants`, `control`, `limits`; `constants`
and `rng` are shared by all. Nothing here imports the project above it (tests/test_layers.py)."""
