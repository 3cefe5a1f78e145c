# gsashape::study: how accurate each surrogate is against a reference, as a
# function of the number of model runs (the model is a callback: no flights here).
gsashape_add_module(NAME study HEADER_DIR surrogate/study PUBLIC_DEPS gsashape::surrogate gsashape::uq)
