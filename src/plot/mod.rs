//! PNG figures (plotters, bitmap backend, embedded DejaVu Sans font).
