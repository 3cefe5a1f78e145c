// gsashape: uncertainty-aware input shaping. All logic is in apps/cli.cpp and
// the cmd_*.cpp files; main only hands over.
#include "apps/cli.hpp"

int main(int argc, char** argv) { return gsashape::app::run(argc, argv); }
