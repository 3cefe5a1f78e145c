#pragma once
// Strict TOML configuration. Every section type is registered once (a static
// ConfigSection in the apps/*.cpp that owns it); loading reads every
// registered section and rejects any key no reader asked for, so a misspelt
// key or a wrong type is an error naming the key, never silently ignored.
// Flags override the config: commands apply their flags after reading it.
#include <any>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <string_view>
#include <typeindex>
#include <utility>
#include <vector>

namespace toml {
inline namespace v3 {
class table;
}
}  // namespace toml

namespace gsashape::app {

/// A read-only view of one TOML table ("plant", "controller.xy", ...). Each
/// get() leaves `value` untouched when the key is absent, converts when it is
/// present, and throws UsageError "config: key 'plant.mass' = \"x\": expected a
/// number" on a wrong type. Every key asked about is recorded as known.
class ConfigTable {
 public:
  /// `dump`, when given, receives every key asked about with its current
  /// (default) value: that is how `gsashape config` prints the defaults.
  ConfigTable(const toml::table* table, std::string path, std::set<std::string>* known,
              toml::table* dump = nullptr);
  void get(std::string_view key, double& value) const;
  void get(std::string_view key, long& value) const;
  void get(std::string_view key, int& value) const;
  void get(std::string_view key, bool& value) const;
  void get(std::string_view key, std::string& value) const;
  void get(std::string_view key, std::vector<double>& value) const;
  void get(std::string_view key, std::vector<std::string>& value) const;
  /// Every leaf of this table, nested tables flattened with dots ("plant.uav_mass"
  /// for `plant.uav_mass = ...` or `"plant.uav_mass" = ...`), in key order (TOML tables are sorted), each
  /// recorded as known: for a table whose keys are data (the [uncertainty] inputs).
  /// @throws UsageError naming the key when a leaf is not a non-empty string.
  std::vector<std::pair<std::string, std::string>> string_leaves() const;
  /// The nested table `key` (possibly absent: then every get() is a no-op).
  ConfigTable table(std::string_view key) const;
  /// "plant.mass" for key "mass" of table "plant": for error messages.
  std::string full_key(std::string_view key) const;

 private:
  const toml::table* table_;
  std::string path_;
  std::set<std::string>* known_;
  toml::table* dump_;
  template <class T>
  void note(std::string_view key, const T& value) const;
};

/// The loaded configuration: one default-constructed-then-overridden value per
/// registered section type.
class AppConfig {
 public:
  /// Defaults only (no file).
  AppConfig();
  /// Parses `path` and applies every registered section reader.
  /// @throws UsageError for a missing or malformed file, an unknown key or a wrong type.
  static AppConfig load(const std::string& path);
  /// Parses TOML `text` (named `path` in messages) as load() does a file.
  /// @throws UsageError as load().
  static AppConfig parse(std::string_view text, const std::string& path);

  /// Every registered key with its value: the defaults, overridden by the
  /// file at `path` when given (which load() has already validated).
  static std::string effective_toml(const std::string& path = "");

  template <class T>
  const T& get() const {
    return *std::any_cast<std::shared_ptr<T>>(sections_.at(std::type_index(typeid(T))));
  }

  /// A copy with the section holding a T replaced by `value`: for a flag that stands for
  /// several config keys at once (`paper --reading`). The copy shares the other sections.
  template <class T>
  AppConfig with(T value) const {
    AppConfig out = *this;
    out.sections_.at(std::type_index(typeid(T))) = std::make_shared<T>(std::move(value));
    return out;
  }

 private:
  void build(const toml::table* root, std::set<std::string>* known, toml::table* dump = nullptr);
  std::map<std::type_index, std::any> sections_;
};

namespace detail {
struct SectionEntry {
  std::string name;
  std::type_index type;
  std::function<std::any()> make_default;
  std::function<void(const ConfigTable&, std::any&)> read;
};
void register_section(SectionEntry entry);
}  // namespace detail

/// Registers TOML section `name` holding a T. `read` fills T from the table.
/// Use once per type, e.g.
///   static const ConfigSection<dynamics::PlantParams> kPlant{"plant", &read_plant};
template <class T>
struct ConfigSection {
  ConfigSection(std::string name, void (*read)(const ConfigTable&, T&)) {
    detail::register_section(detail::SectionEntry{
        std::move(name), std::type_index(typeid(T)),
        [] { return std::any(std::make_shared<T>()); },
        [read](const ConfigTable& t, std::any& a) { read(t, *std::any_cast<std::shared_ptr<T>>(a)); }});
  }
};

}  // namespace gsashape::app
