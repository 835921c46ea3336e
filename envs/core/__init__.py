"""Physics only: pure, batched numpy functions (leading axis = environment). No gymnasium."""
