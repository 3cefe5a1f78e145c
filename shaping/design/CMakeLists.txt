# gsashape::design: the flight as a model of named uncertain inputs, the design
# estimators, the NLopt shaper optimiser and the verification of a design.
gsashape_add_module(NAME design HEADER_DIR shaping/design
                    PUBLIC_DEPS gsashape::shaping gsashape::dynamics gsashape::uq gsashape::surrogate
                    PRIVATE_DEPS NLopt::nlopt GLPK::glpk)
