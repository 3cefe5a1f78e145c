# gsashape::mpi: the MPI executor of uq's batch evaluator (flights spread over
# ranks). Built only when MPI is found (GSASHAPE_MPI).
gsashape_add_module(NAME mpi HEADER_DIR uq/mpi PUBLIC_DEPS gsashape::uq PRIVATE_DEPS MPI::MPI_CXX)
