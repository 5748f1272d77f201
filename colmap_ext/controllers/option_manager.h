// The product's one command-line / INI option parser, COLMAP-style:
//   --Section.option value      (bools as 0/1, true/false)
//   --database_path, --image_path, --output_path, ... (top-level options)
//   --project_path file.ini     ([Section] blocks with option=value lines)
//   -h / --help                 lists every option with its default
// An option that chooses among names binds to an enum field (AddEnumOption): the
// enum's one name table (colmap_ext/util/enum_names.h) is parsed, listed in -h,
// named in errors and written to INI files here, and nowhere else.
// Options bind to fields of the commands' option structs. Sections declared
// as pass-through (e.g. SiftMatching) are accepted verbatim and forwarded to
// COLMAP. Command-line values override the INI file.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "colmap_ext/util/enum_names.h"

namespace boost {
namespace program_options {
class options_description;
}
}  // namespace boost

namespace salientgs {

class OptionManager {
 public:
  explicit OptionManager(std::string command_name);
  ~OptionManager();

  // `name` is "Section.option" or a top-level name ("database_path").
  // The field's current value is the default.
  void AddDefaultOption(const std::string& name, bool* option, const std::string& help);
  void AddDefaultOption(const std::string& name, int* option, const std::string& help);
  void AddDefaultOption(const std::string& name, double* option, const std::string& help);
  void AddDefaultOption(const std::string& name, std::string* option, const std::string& help);
  void AddRequiredOption(const std::string& name, std::string* option, const std::string& help);
  // An option whose value is one of the names of Enum's table (EnumNames, found by
  // argument-dependent lookup); -h lists them, any other name is an error naming the
  // option and the allowed names, WriteIni writes the name.
  template <typename Enum>
  void AddEnumOption(const std::string& name, Enum* option, const std::string& help) {
    std::vector<std::string> names;
    for (const EnumName<Enum>& e : EnumNames(Enum{})) names.emplace_back(e.name);
    AddNamedOption(
        name, std::move(names), [option] { return std::string(EnumToName(*option)); },
        [option](const std::string& value) { return EnumFromName(value, option); }, help);
  }

  // Accepts any --Section.* option and keeps it, in order, for forwarding.
  void AddPassThroughSection(const std::string& section, const std::string& help);
  // ["--Section.key", "value", ...] for every pass-through option given.
  std::vector<std::string> PassThroughArgs(const std::string& section) const;
  // The pass-through values of a section as key -> value.
  std::map<std::string, std::string> PassThroughValues(const std::string& section) const;
  // Keeps ["--Section.key", "value", ...] (as PassThroughArgs returns them) as if they had
  // been given, e.g. for WriteIni from typed options; throws salientgs::Error for an
  // argument outside the pass-through `section` or one without a value.
  void SetPassThroughArgs(const std::string& section, const std::vector<std::string>& args);

  // Parses argv (argv[0] is the command name, as in `colmap <command> ...`).
  // Returns false when help was printed or an error was reported (to stderr,
  // naming the option); check HelpRequested() to tell the two apart.
  bool Parse(int argc, char** argv);
  bool Parse(const std::vector<std::string>& args);
  bool HelpRequested() const { return help_requested_; }
  // True when the user set this option (command line or INI), not the default.
  bool IsSet(const std::string& name) const;

  // Writes every registered option with its current value as an INI file
  // (top-level options first, then [Section] blocks); written atomically.
  void WriteIni(const std::string& path) const;
  // Help text listing every option with its default.
  std::string HelpText() const;

 private:
  // The type-erased half of AddEnumOption: `get` spells the field's value, `set`
  // assigns the value named (false when it is not one of `names`).
  void AddNamedOption(const std::string& name, std::vector<std::string> names, std::function<std::string()> get,
                      std::function<bool(const std::string&)> set, const std::string& help);

  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool help_requested_ = false;
};

}  // namespace salientgs
