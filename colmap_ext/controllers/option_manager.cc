#include "colmap_ext/controllers/option_manager.h"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"

namespace salientgs {
namespace {

enum class OptionType { kBool, kInt, kDouble, kString, kNamed };

struct OptionEntry {
  std::string name;
  OptionType type;
  void* field;
  std::string default_value;
  std::string help;
  bool required = false;
  // kNamed (an enum field, AddEnumOption): its names, and the field spelled and set by name.
  std::vector<std::string> names;
  std::function<std::string()> get_name;
  std::function<bool(const std::string&)> set_by_name;
  bool is_set = false;
};

std::string JoinNames(const std::vector<std::string>& names) {
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : " | ") + n;
  return list;
}

std::string ValueToString(const OptionEntry& entry) {
  const OptionType type = entry.type;
  const void* field = entry.field;
  std::ostringstream ss;
  switch (type) {
    case OptionType::kBool: ss << (*static_cast<const bool*>(field) ? 1 : 0); break;
    case OptionType::kInt: ss << *static_cast<const int*>(field); break;
    case OptionType::kDouble: ss.precision(17); ss << *static_cast<const double*>(field); break;
    case OptionType::kString: ss << *static_cast<const std::string*>(field); break;
    case OptionType::kNamed: ss << entry.get_name(); break;
  }
  return ss.str();
}

// Returns an empty string on success, else what is wrong with `value`.
std::string AssignValue(const OptionEntry& entry, const std::string& value) {
  switch (entry.type) {
    case OptionType::kBool: {
      const std::string v = ToLower(value);
      if (v == "1" || v == "true" || v == "yes" || v == "on") {
        *static_cast<bool*>(entry.field) = true;
      } else if (v == "0" || v == "false" || v == "no" || v == "off") {
        *static_cast<bool*>(entry.field) = false;
      } else {
        return "expected a boolean (0 or 1), got '" + value + "'";
      }
      return "";
    }
    case OptionType::kInt: {
      char* end = nullptr;
      errno = 0;
      const long v = std::strtol(value.c_str(), &end, 10);
      if (value.empty() || *end != '\0' || errno == ERANGE || v < INT32_MIN || v > INT32_MAX) {
        return "expected an integer, got '" + value + "'";
      }
      *static_cast<int*>(entry.field) = static_cast<int>(v);
      return "";
    }
    case OptionType::kDouble: {
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || errno == ERANGE) return "expected a number, got '" + value + "'";
      *static_cast<double*>(entry.field) = v;
      return "";
    }
    case OptionType::kString:
      *static_cast<std::string*>(entry.field) = value;
      return "";
    case OptionType::kNamed:
      if (!entry.set_by_name(value)) return "'" + value + "' is not one of " + JoinNames(entry.names);
      return "";
  }
  return "unsupported option type";
}

std::string SectionOf(const std::string& name) {
  const size_t dot = name.find('.');
  return dot == std::string::npos ? "" : name.substr(0, dot);
}

}  // namespace

struct OptionManager::Impl {
  std::string command;
  std::vector<OptionEntry> entries;
  std::vector<std::pair<std::string, std::string>> pass_sections;  // (section, help)
  std::vector<std::pair<std::string, std::string>> pass_values;     // (Section.key, value)
  std::string project_path;

  OptionEntry* Find(const std::string& name) {
    for (auto& e : entries) {
      if (e.name == name) return &e;
    }
    return nullptr;
  }
  bool IsPassThrough(const std::string& name) const {
    const std::string section = SectionOf(name);
    for (const auto& [s, h] : pass_sections) {
      if (s == section) return true;
    }
    return false;
  }
  void Add(OptionEntry entry) {
    THROW_CHECK_MSG(Find(entry.name) == nullptr, "option " << entry.name << " registered twice");
    entry.default_value = ValueToString(entry);
    entries.push_back(std::move(entry));
  }
  // Sets one option; returns an error message or "".
  std::string Set(const std::string& name, const std::string& value, const std::string& origin) {
    if (OptionEntry* e = Find(name)) {
      const std::string problem = AssignValue(*e, value);
      if (!problem.empty()) return "Invalid value for --" + name + " (" + origin + "): " + problem;
      e->is_set = true;
      return "";
    }
    if (IsPassThrough(name)) {
      auto it = std::find_if(pass_values.begin(), pass_values.end(),
                             [&](const auto& kv) { return kv.first == name; });
      if (it != pass_values.end()) {
        it->second = value;
      } else {
        pass_values.emplace_back(name, value);
      }
      return "";
    }
    return "Unknown option --" + name + " (" + origin + "); run `colmap " + command + " -h` for the list";
  }
  std::string LoadIni(const std::string& path) {
    std::ifstream f(path);
    if (!f) return "Cannot read --project_path " + path;
    std::string line, section;
    int line_number = 0;
    while (std::getline(f, line)) {
      ++line_number;
      line = Trim(line);
      if (line.empty() || line[0] == '#' || line[0] == ';') continue;
      const std::string origin = path + ":" + std::to_string(line_number);
      if (line.front() == '[') {
        if (line.back() != ']') return "Malformed section header in " + origin + ": " + line;
        section = Trim(line.substr(1, line.size() - 2));
        continue;
      }
      const size_t eq = line.find('=');
      if (eq == std::string::npos) return "Expected key=value in " + origin + ": " + line;
      const std::string key = Trim(line.substr(0, eq));
      const std::string value = Trim(line.substr(eq + 1));
      const std::string name = section.empty() ? key : section + "." + key;
      if (name == "project_path") continue;
      const std::string err = Set(name, value, origin);
      if (!err.empty()) return err;
    }
    return "";
  }
};

static OptionEntry MakeEntry(const std::string& name, OptionType type, void* field, const std::string& help) {
  OptionEntry e;
  e.name = name;
  e.type = type;
  e.field = field;
  e.help = help;
  return e;
}

OptionManager::OptionManager(std::string command_name) : impl_(new Impl) {
  impl_->command = std::move(command_name);
}

OptionManager::~OptionManager() = default;

void OptionManager::AddDefaultOption(const std::string& name, bool* option, const std::string& help) {
  impl_->Add(MakeEntry(name, OptionType::kBool, option, help));
}
void OptionManager::AddDefaultOption(const std::string& name, int* option, const std::string& help) {
  impl_->Add(MakeEntry(name, OptionType::kInt, option, help));
}
void OptionManager::AddDefaultOption(const std::string& name, double* option, const std::string& help) {
  impl_->Add(MakeEntry(name, OptionType::kDouble, option, help));
}
void OptionManager::AddDefaultOption(const std::string& name, std::string* option, const std::string& help) {
  impl_->Add(MakeEntry(name, OptionType::kString, option, help));
}
void OptionManager::AddRequiredOption(const std::string& name, std::string* option, const std::string& help) {
  OptionEntry e = MakeEntry(name, OptionType::kString, option, help);
  e.required = true;
  impl_->Add(std::move(e));
}
void OptionManager::AddNamedOption(const std::string& name, std::vector<std::string> names,
                                   std::function<std::string()> get, std::function<bool(const std::string&)> set,
                                   const std::string& help) {
  OptionEntry e = MakeEntry(name, OptionType::kNamed, nullptr, help);
  e.names = std::move(names);
  e.get_name = std::move(get);
  e.set_by_name = std::move(set);
  const std::string current = e.get_name();
  THROW_CHECK_MSG(std::find(e.names.begin(), e.names.end(), current) != e.names.end(),
                  "option " << name << ": the default is not one of " << JoinNames(e.names));
  impl_->Add(std::move(e));
}

void OptionManager::AddPassThroughSection(const std::string& section, const std::string& help) {
  impl_->pass_sections.emplace_back(section, help);
}

std::vector<std::string> OptionManager::PassThroughArgs(const std::string& section) const {
  std::vector<std::string> args;
  for (const auto& [name, value] : impl_->pass_values) {
    if (SectionOf(name) == section) {
      args.push_back("--" + name);
      args.push_back(value);
    }
  }
  return args;
}

std::map<std::string, std::string> OptionManager::PassThroughValues(const std::string& section) const {
  std::map<std::string, std::string> values;
  for (const auto& [name, value] : impl_->pass_values) {
    if (SectionOf(name) == section) values[name.substr(section.size() + 1)] = value;
  }
  return values;
}

void OptionManager::SetPassThroughArgs(const std::string& section, const std::vector<std::string>& args) {
  THROW_CHECK_MSG(args.size() % 2 == 0, "--" << section << ".* arguments come as option, value pairs");
  for (size_t i = 0; i < args.size(); i += 2) {
    const std::string name = StartsWith(args[i], "--") ? args[i].substr(2) : "";
    THROW_CHECK_MSG(SectionOf(name) == section && impl_->IsPassThrough(name),
                    "'" << args[i] << "' is no option of the pass-through section " << section);
    const std::string err = impl_->Set(name, args[i + 1], "pass-through");
    THROW_CHECK_MSG(err.empty(), err);
  }
}

bool OptionManager::Parse(int argc, char** argv) {
  std::vector<std::string> args;
  for (int i = 1; i < argc; ++i) args.emplace_back(argv[i]);
  return Parse(args);
}

bool OptionManager::Parse(const std::vector<std::string>& args) {
  help_requested_ = false;
  // Split into (name, value) pairs first so --project_path can be applied before the rest.
  std::vector<std::pair<std::string, std::string>> given;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "-h" || arg == "--help") {
      help_requested_ = true;
      std::cout << HelpText();
      return false;
    }
    if (!StartsWith(arg, "--") || arg.size() == 2) {
      std::cerr << "ERROR: unexpected argument '" << arg << "' for colmap " << impl_->command
                << " (options look like --Section.option value)" << std::endl;
      return false;
    }
    std::string name = arg.substr(2), value;
    const size_t eq = name.find('=');
    if (eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    } else {
      if (i + 1 >= args.size()) {
        std::cerr << "ERROR: option --" << name << " needs a value" << std::endl;
        return false;
      }
      value = args[++i];
    }
    given.emplace_back(name, value);
  }
  for (const auto& [name, value] : given) {
    if (name == "project_path") {
      impl_->project_path = value;
      const std::string err = impl_->LoadIni(value);
      if (!err.empty()) {
        std::cerr << "ERROR: " << err << std::endl;
        return false;
      }
    }
  }
  for (const auto& [name, value] : given) {
    if (name == "project_path") continue;
    const std::string err = impl_->Set(name, value, "command line");
    if (!err.empty()) {
      std::cerr << "ERROR: " << err << std::endl;
      return false;
    }
  }
  for (const auto& e : impl_->entries) {
    if (e.required && !e.is_set) {
      std::cerr << "ERROR: colmap " << impl_->command << " needs --" << e.name << " (" << e.help << ")"
                << std::endl;
      return false;
    }
  }
  return true;
}

bool OptionManager::IsSet(const std::string& name) const {
  for (const auto& e : impl_->entries) {
    if (e.name == name) return e.is_set;
  }
  for (const auto& [n, v] : impl_->pass_values) {
    if (n == name) return true;
  }
  return false;
}

void OptionManager::WriteIni(const std::string& path) const {
  // Group by section, keeping the order of first registration.
  std::vector<std::string> sections = {""};
  for (const auto& e : impl_->entries) {
    const std::string s = SectionOf(e.name);
    if (std::find(sections.begin(), sections.end(), s) == sections.end()) sections.push_back(s);
  }
  for (const auto& [name, v] : impl_->pass_values) {
    const std::string s = SectionOf(name);
    if (std::find(sections.begin(), sections.end(), s) == sections.end()) sections.push_back(s);
  }
  std::ostringstream out;
  out << "# colmap " << impl_->command << " options (SalientGS)\n";
  for (const auto& section : sections) {
    std::ostringstream block;
    for (const auto& e : impl_->entries) {
      if (SectionOf(e.name) != section) continue;
      const std::string key = section.empty() ? e.name : e.name.substr(section.size() + 1);
      block << key << "=" << ValueToString(e) << "\n";
    }
    for (const auto& [name, value] : impl_->pass_values) {
      if (SectionOf(name) == section) block << name.substr(section.size() + 1) << "=" << value << "\n";
    }
    if (block.str().empty()) continue;
    if (!section.empty()) out << "[" << section << "]\n";
    out << block.str();
  }
  WriteFileAtomically(path, [&](const std::string& tmp) {
    std::ofstream f(tmp);
    f << out.str();
    if (!f) THROW_ERROR("Cannot write " << path);
  });
}

std::string OptionManager::HelpText() const {
  std::ostringstream out;
  out << "Usage: colmap " << impl_->command << " [options]\n\nOptions (default in brackets):\n";
  out << "  -h, --help\n      this list\n  --project_path arg\n      INI file with options "
         "([Section] blocks); command-line values override it\n";
  for (const auto& e : impl_->entries) {
    out << "  --" << e.name << " arg";
    if (e.required) {
      out << " (required)";
    } else {
      out << " [" << e.default_value << "]";
    }
    out << "\n      " << e.help;
    if (!e.names.empty()) out << " {" << JoinNames(e.names) << "}";
    out << "\n";
  }
  for (const auto& [section, help] : impl_->pass_sections) {
    out << "  --" << section << ".* arg\n      " << help << "\n";
  }
  return out.str();
}

}  // namespace salientgs
