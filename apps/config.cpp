#include "apps/config.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "apps/cli.hpp"
#include "apps/io.hpp"

namespace gsashape::app {
namespace {

std::vector<detail::SectionEntry>& sections() {
  static std::vector<detail::SectionEntry> entries;
  return entries;
}

std::string node_text(const toml::node& node) {
  std::ostringstream os;
  if (auto s = node.as_string()) {
    os << '"' << s->get() << '"';
  } else {
    node.visit([&os](const auto& n) { os << n; });
  }
  std::string text = os.str();
  if (const auto nl = text.find('\n'); nl != std::string::npos) text = text.substr(0, nl) + " ...";
  return text;
}

std::string first_line_of(const std::string& text) { return text.substr(0, text.find('\n')); }

[[noreturn]] void wrong_type(const std::string& key, const toml::node& node, const char* expected) {
  throw UsageError("config: key '" + key + "' = " + node_text(node) + ": expected " + expected);
}

// Every leaf key in the file, as a dotted path, for the unknown-key check.
void collect_keys(const toml::table& table, const std::string& prefix,
                  std::vector<std::string>& out) {
  for (const auto& [key, node] : table) {
    const std::string path = prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    if (const auto* sub = node.as_table()) {
      collect_keys(*sub, path, out);
    } else {
      out.push_back(path);
    }
  }
}

// Runs a callback when the scope ends: every get() records the key's final
// value, whichever return path it takes.
template <class F>
struct NoteOnExit {
  F f;
  ~NoteOnExit() { f(); }
};
template <class F>
NoteOnExit(F) -> NoteOnExit<F>;

}  // namespace

namespace detail {
void register_section(SectionEntry entry) { sections().push_back(std::move(entry)); }
}  // namespace detail

ConfigTable::ConfigTable(const toml::table* table, std::string path, std::set<std::string>* known,
                         toml::table* dump)
    : table_(table), path_(std::move(path)), known_(known), dump_(dump) {}

template <class T>
void ConfigTable::note(std::string_view key, const T& value) const {
  if (dump_ == nullptr) return;
  toml::table* t = dump_;
  std::string rest = path_;
  while (!rest.empty()) {
    const auto dot = rest.find('.');
    const std::string part = rest.substr(0, dot);
    auto [it, inserted] = t->insert(part, toml::table{});
    t = it->second.as_table();
    rest = dot == std::string::npos ? "" : rest.substr(dot + 1);
  }
  if constexpr (std::is_same_v<T, std::vector<double>> || std::is_same_v<T, std::vector<std::string>>) {
    toml::array a;
    for (const auto& v : value) a.push_back(v);
    t->insert_or_assign(key, std::move(a));
  } else {
    t->insert_or_assign(key, value);
  }
}

std::string ConfigTable::full_key(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

namespace {
const toml::node* lookup(const toml::table* table, std::string_view key) {
  return table == nullptr ? nullptr : table->get(key);
}
}  // namespace

void ConfigTable::get(std::string_view key, double& value) const {
  if (known_) known_->insert(full_key(key));
  const NoteOnExit noted{[&] { note(key, value); }};
  const toml::node* node = lookup(table_, key);
  if (node == nullptr) return;
  if (auto v = node->value<double>(); v && (node->is_floating_point() || node->is_integer())) {
    if (!std::isfinite(*v)) wrong_type(full_key(key), *node, "a finite number");
    value = *v;
    return;
  }
  wrong_type(full_key(key), *node, "a number");
}

void ConfigTable::get(std::string_view key, long& value) const {
  if (known_) known_->insert(full_key(key));
  const NoteOnExit noted{[&] { note(key, value); }};
  const toml::node* node = lookup(table_, key);
  if (node == nullptr) return;
  if (!node->is_integer()) wrong_type(full_key(key), *node, "an integer");
  value = static_cast<long>(node->as_integer()->get());
}

void ConfigTable::get(std::string_view key, int& value) const {
  long wide = value;
  get(key, wide);
  if (wide < std::numeric_limits<int>::min() || wide > std::numeric_limits<int>::max()) {
    throw UsageError("config: key '" + full_key(key) + "' = " + std::to_string(wide) +
                     ": expected an integer within +-" +
                     std::to_string(std::numeric_limits<int>::max()));
  }
  value = static_cast<int>(wide);
}

void ConfigTable::get(std::string_view key, bool& value) const {
  if (known_) known_->insert(full_key(key));
  const NoteOnExit noted{[&] { note(key, value); }};
  const toml::node* node = lookup(table_, key);
  if (node == nullptr) return;
  if (!node->is_boolean()) wrong_type(full_key(key), *node, "true or false");
  value = node->as_boolean()->get();
}

void ConfigTable::get(std::string_view key, std::string& value) const {
  if (known_) known_->insert(full_key(key));
  const NoteOnExit noted{[&] { note(key, value); }};
  const toml::node* node = lookup(table_, key);
  if (node == nullptr) return;
  if (!node->is_string()) wrong_type(full_key(key), *node, "a string");
  // An empty string must not silently mean the default (the keys whose empty
  // value has a meaning are read as such before this check).
  if (node->as_string()->get().empty() && !value.empty()) {
    wrong_type(full_key(key), *node, "a non-empty string (omit the key for the default)");
  }
  value = node->as_string()->get();
}

void ConfigTable::get(std::string_view key, std::vector<double>& value) const {
  if (known_) known_->insert(full_key(key));
  const NoteOnExit noted{[&] { note(key, value); }};
  const toml::node* node = lookup(table_, key);
  if (node == nullptr) return;
  const auto* array = node->as_array();
  if (array == nullptr) wrong_type(full_key(key), *node, "an array of numbers");
  std::vector<double> out;
  for (const auto& element : *array) {
    auto v = element.value<double>();
    if (!v || !(element.is_floating_point() || element.is_integer()) || !std::isfinite(*v)) {
      wrong_type(full_key(key), *node, "an array of finite numbers");
    }
    out.push_back(*v);
  }
  value = std::move(out);
}

void ConfigTable::get(std::string_view key, std::vector<std::string>& value) const {
  if (known_) known_->insert(full_key(key));
  const NoteOnExit noted{[&] { note(key, value); }};
  const toml::node* node = lookup(table_, key);
  if (node == nullptr) return;
  const auto* array = node->as_array();
  if (array == nullptr) wrong_type(full_key(key), *node, "an array of strings");
  std::vector<std::string> out;
  for (const auto& element : *array) {
    if (!element.is_string()) wrong_type(full_key(key), *node, "an array of strings");
    out.push_back(element.as_string()->get());
  }
  value = std::move(out);
}

namespace {
void string_leaves_of(const toml::table& table, const std::string& prefix,
                      const ConfigTable& owner,
                      std::vector<std::pair<std::string, std::string>>& out) {
  for (const auto& [key, node] : table) {
    const std::string path = prefix.empty() ? std::string(key.str())
                                            : prefix + "." + std::string(key.str());
    if (const auto* sub = node.as_table()) {
      string_leaves_of(*sub, path, owner, out);
    } else if (!node.is_string() || node.as_string()->get().empty()) {
      wrong_type(owner.full_key(path), node, "a non-empty string");
    } else {
      out.emplace_back(path, node.as_string()->get());
    }
  }
}
}  // namespace

std::vector<std::pair<std::string, std::string>> ConfigTable::string_leaves() const {
  std::vector<std::pair<std::string, std::string>> out;
  if (table_ != nullptr) string_leaves_of(*table_, "", *this, out);
  if (known_) {
    for (const auto& [key, value] : out) known_->insert(full_key(key));
  }
  return out;
}

ConfigTable ConfigTable::table(std::string_view key) const {
  const toml::node* node = lookup(table_, key);
  if (node != nullptr && !node->is_table()) {
    throw UsageError("config: key '" + full_key(key) + "' = " + node_text(*node) +
                     ": expected a table");
  }
  return ConfigTable(node ? node->as_table() : nullptr, full_key(key), known_, dump_);
}

AppConfig::AppConfig() { build(nullptr, nullptr); }

void AppConfig::build(const toml::table* root, std::set<std::string>* known, toml::table* dump) {
  ConfigTable top(root, "", known, dump);
  for (const auto& entry : sections()) {
    std::any value = entry.make_default();
    // A dotted name ("controller.xy") walks nested tables.
    ConfigTable t = top;
    std::string rest = entry.name;
    while (true) {
      const auto dot = rest.find('.');
      t = t.table(rest.substr(0, dot));
      if (dot == std::string::npos) break;
      rest = rest.substr(dot + 1);
    }
    entry.read(t, value);
    sections_[entry.type] = std::move(value);
  }
}

std::string AppConfig::effective_toml(const std::string& path) {
  toml::table root;
  if (!path.empty()) root = toml::parse_file(path);  // already validated by load()
  toml::table dump;
  AppConfig config;
  config.build(&root, nullptr, &dump);
  std::ostringstream os;
  os << dump << "\n";
  return os.str();
}

AppConfig AppConfig::load(const std::string& path) {
  return parse(read_file("--config", path), path);
}

AppConfig AppConfig::parse(std::string_view text, const std::string& path) {
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw UsageError("config: " + path + ":" + std::to_string(where.line) + ":" +
                     std::to_string(where.column) + ": " +
                     first_line_of(std::string(e.description())));
  }
  AppConfig config;
  std::set<std::string> known;
  config.build(&root, &known);
  std::vector<std::string> present;
  collect_keys(root, "", present);
  for (const auto& key : present) {
    if (known.count(key) == 0) {
      throw UsageError("config: unknown key '" + key + "' in " + path +
                       ": expected one of the documented keys (docs/configuration.md)");
    }
  }
  return config;
}

}  // namespace gsashape::app
