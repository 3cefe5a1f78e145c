#include "apps/report/table.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "apps/format.hpp"

namespace gsashape::app {

Cell Cell::num(double v, int precision) {
  Cell c;
  c.number = v;
  c.precision = precision;
  return c;
}

Cell Cell::str(std::string s) {
  Cell c;
  c.text = std::move(s);
  return c;
}

std::string Cell::format() const {
  if (!number) return text.empty() ? "-" : text;
  if (!std::isfinite(*number)) return "nan";
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << *number;
  return s.str();
}

namespace {

// Display width in code points (UTF-8 continuation bytes do not count).
std::size_t display_width(const std::string& s) {
  std::size_t n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80;
  return n;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

}  // namespace

std::string html_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Table::text() const {
  std::vector<std::size_t> width(columns.size(), 0);
  for (std::size_t j = 0; j < columns.size(); ++j) width[j] = display_width(columns[j]);
  for (const auto& r : rows) {
    for (std::size_t j = 0; j < r.size() && j < width.size(); ++j) {
      width[j] = std::max(width[j], display_width(r[j].format()));
    }
  }
  std::ostringstream s;
  s << title << "\n";
  if (!note.empty()) s << "  " << note << "\n";
  auto line = [&](const std::vector<std::string>& cells, const std::vector<bool>& right) {
    s << " ";
    for (std::size_t j = 0; j < cells.size(); ++j) {
      const std::size_t pad = width[j] - display_width(cells[j]);
      s << " ";
      if (right[j]) s << std::string(pad, ' ');
      s << cells[j];
      if (!right[j]) s << std::string(pad, ' ');
    }
    s << "\n";
  };
  std::vector<bool> numeric(columns.size(), false);
  for (std::size_t j = 0; j < columns.size(); ++j) {
    numeric[j] = !rows.empty() && std::all_of(rows.begin(), rows.end(), [&](const auto& r) {
      return j < r.size() && (r[j].number || r[j].text == "-" || r[j].text.empty());
    });
  }
  line(columns, numeric);
  for (const auto& r : rows) {
    std::vector<std::string> cells;
    for (std::size_t j = 0; j < columns.size(); ++j) {
      cells.push_back(j < r.size() ? r[j].format() : "-");
    }
    line(cells, numeric);
  }
  return s.str();
}

std::string Table::csv() const {
  std::ostringstream s;
  for (std::size_t j = 0; j < columns.size(); ++j) s << (j ? "," : "") << csv_field(columns[j]);
  s << "\n";
  for (const auto& r : rows) {
    for (std::size_t j = 0; j < r.size(); ++j) {
      s << (j ? "," : "");
      if (r[j].number)
        s << fmt(*r[j].number);
      else
        s << csv_field(r[j].text);
    }
    s << "\n";
  }
  return s.str();
}

std::string Table::html() const {
  std::ostringstream s;
  s << "<table id=\"" << html_escape(id) << "\">\n<caption>" << html_escape(title);
  if (!note.empty()) s << "<br><span class=\"note\">" << html_escape(note) << "</span>";
  s << "</caption>\n<thead><tr>";
  for (const auto& c : columns) s << "<th>" << html_escape(c) << "</th>";
  s << "</tr></thead>\n<tbody>\n";
  for (const auto& r : rows) {
    s << "<tr>";
    for (const auto& c : r) {
      s << (c.number ? "<td class=\"num\">" : "<td>") << html_escape(c.format()) << "</td>";
    }
    s << "</tr>\n";
  }
  s << "</tbody></table>\n<p class=\"files\">data: <a href=\"data/" << html_escape(id) << ".csv\">"
    << html_escape(id) << ".csv</a></p>\n";
  return s.str();
}

nlohmann::json Table::json() const {
  nlohmann::json rs = nlohmann::json::array();
  for (const auto& r : rows) {
    nlohmann::json jr = nlohmann::json::array();
    for (const auto& c : r) {
      if (c.number)
        jr.push_back(std::isfinite(*c.number) ? nlohmann::json(*c.number) : nlohmann::json());
      else
        jr.push_back(c.text);
    }
    rs.push_back(jr);
  }
  return {{"id", id}, {"title", title}, {"note", note}, {"columns", columns}, {"rows", rs}};
}

std::string output_label(std::size_t output) { return output == 0 ? "R_α" : "R_β"; }

std::string shaper_summary(const dynamics::Shaper& s) {
  std::ostringstream o;
  const std::size_t n = s.size();
  o << n << (n == 1 ? " impulse, " : " impulses, ") << std::fixed << std::setprecision(4)
    << s.duration() << " s";
  return o.str();
}

}  // namespace gsashape::app
