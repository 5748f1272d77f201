// libFuzzer target: an INI file given as --project_path (every option kind registered) must parse
// or be reported as an error (Parse returns false), never crash or throw.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "colmap_ext/controllers/option_manager.h"

namespace fuzz {
enum class Mode { kA, kB };
inline const auto& EnumNames(Mode) {
  static constexpr salientgs::EnumName<Mode> kNames[] = {{Mode::kA, "a"}, {Mode::kB, "b"}};
  return kNames;
}
}  // namespace fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/fuzz_read_ini_" + std::to_string(getpid()) + ".ini";
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  bool b = false;
  int i = 3;
  double d = 0.5;
  std::string s = "x", required;
  fuzz::Mode choice = fuzz::Mode::kA;
  salientgs::OptionManager om("fuzz");
  om.AddRequiredOption("database_path", &required, "a required option");
  om.AddDefaultOption("Section.flag", &b, "a bool");
  om.AddDefaultOption("Section.count", &i, "an int");
  om.AddDefaultOption("Section.ratio", &d, "a double");
  om.AddDefaultOption("Other.name", &s, "a string");
  om.AddEnumOption("Other.mode", &choice, "a choice");
  om.AddPassThroughSection("SiftMatching", "forwarded");
  om.Parse(std::vector<std::string>{"--project_path", path});
  return 0;
}
