gsashape_add_module(NAME shaping PUBLIC_DEPS gsashape::dynamics gsashape::uq gsashape::surrogate
                    PRIVATE_DEPS NLopt::nlopt)
