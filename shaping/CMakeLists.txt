# Shaper theory (the Shaper type, classic shapers, residual vibration, mode
# identification) needs the flight alone; the GSA design in design/ is its own
# library on top of it, uq and surrogate.
gsashape_add_module(NAME shaping PUBLIC_DEPS gsashape::dynamics)
add_subdirectory(design)
