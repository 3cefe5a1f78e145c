gsashape_add_module(NAME surrogate PUBLIC_DEPS gsashape::uq Eigen3::Eigen PRIVATE_DEPS SuiteSparse::SPQR)
# gsashape::study: the surrogate-accuracy study, fed flights through a model callback.
add_subdirectory(study)
