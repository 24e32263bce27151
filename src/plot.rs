//! Plots (PNG and SVG) with an embedded font, so no system font library is needed.
