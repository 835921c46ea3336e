"""Renderers: one module per env with `render_frame(task, i) -> (H, W, 3) uint8`, imported lazily by the
task; `figure` holds the shared matplotlib helpers and the `human` window."""
