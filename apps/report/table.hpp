#pragma once
// The report's tables: cells with their precision, a table as aligned text,
// CSV, HTML and JSON; the labels every section uses.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "dynamics/reference.hpp"

namespace gsashape::app {

/// One table cell: a number printed with `precision` decimals, or text.
/// A missing number is text "-" (never a fake value).
struct Cell {
  std::optional<double> number;
  std::string text;
  int precision = 4;
  static Cell num(double v, int precision = 4);
  static Cell str(std::string s);
  std::string format() const;
};

/// A table of the report, also written as DIR/data/<id>.csv.
struct Table {
  std::string id;     ///< file stem, e.g. "table_III"
  std::string title;  ///< e.g. "Table III: ..."
  std::string note;   ///< a sentence under the title (source, seeds, units)
  std::vector<std::string> columns;
  std::vector<std::vector<Cell>> rows;
  /// Aligned plain text with the title and note.
  std::string text() const;
  /// CSV: header row, numbers at full precision, text quoted when needed.
  std::string csv() const;
  /// An HTML <table> with the title as caption (numbers right-aligned).
  std::string html() const;
  /// {"id", "title", "note", "columns", "rows"} (numbers as numbers, text as strings).
  nlohmann::json json() const;
};

/// "range_alpha_deg" -> "R_α" style labels.
std::string output_label(std::size_t output);

/// The identity of a shaper row: "4 impulses, 1.7803 s".
std::string shaper_summary(const dynamics::Shaper& s);

/// HTML-escapes text (&, <, >, ").
std::string html_escape(const std::string& text);

}  // namespace gsashape::app
