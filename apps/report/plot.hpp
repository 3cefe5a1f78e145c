#pragma once
// Figures for the HTML report, drawn by gnuplot (Debian's gnuplot-nox, the
// pngcairo terminal). The report writes each figure's data as CSV and a
// gnuplot script beside it, then runs the script, so every figure can be
// redrawn by hand with `gnuplot gnuplot/NAME.gp` from the report directory.
#include <string>

namespace gsashape::app {

/// The gnuplot program: $GSASHAPE_GNUPLOT if set (tests use it to simulate a
/// missing gnuplot), else "gnuplot" from PATH.
std::string gnuplot_program();

/// Checks that gnuplot runs and has the pngcairo terminal.
/// @throws ComputationError (exit 1) naming the program and how to install it.
void require_gnuplot();

/// Writes `script` to DIR/gnuplot/NAME.gp and runs it with DIR as the working
/// directory (so the script's paths are relative to the report). The script
/// must write `output` (relative to DIR).
/// @throws ComputationError with gnuplot's first error line if gnuplot fails or
/// `output` is missing or empty afterwards.
void run_gnuplot(const std::string& dir, const std::string& name, const std::string& script,
                 const std::string& output);

/// A gnuplot string literal: "text" with backslashes and quotes escaped.
std::string gp_quote(const std::string& text);

/// The common preamble of every figure: pngcairo terminal of the given size
/// [px], CSV input with a header row, grid, and the output file.
std::string gp_preamble(const std::string& output, int width_px, int height_px);

}  // namespace gsashape::app
