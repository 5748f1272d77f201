#include "colmap_ext/controllers/colmap_runner.h"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>

#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"
#include "colmap_ext/util/subprocess.h"
#include "colmap_ext/util/timer.h"

namespace salientgs {

namespace {

// Whether `candidate` is this program, or our front-end installed elsewhere (it marks
// itself with a sibling file): handing a command to it would run us again, forever.
bool IsOurFrontEnd(const std::string& candidate) {
  std::error_code ec;
  const std::string self = std::filesystem::canonical(CurrentExecutablePath(), ec).string();
  const std::string target = std::filesystem::canonical(candidate, ec).string();
  if (!ec && target == self) return true;
  return ExistsFile(candidate + ".salientgs") || (!target.empty() && ExistsFile(target + ".salientgs"));
}

}  // namespace

std::string FindRealColmapExecutable() {
  if (const char* env = std::getenv("SALIENTGS_COLMAP_EXE"); env && *env) {
    if (access(env, X_OK) != 0) {
      THROW_ERROR("SALIENTGS_COLMAP_EXE=" << env << " is not an executable file");
    }
    if (IsOurFrontEnd(env)) {
      THROW_ERROR("SALIENTGS_COLMAP_EXE=" << env << " is SalientGS's own `colmap` front-end, not COLMAP 3.8; "
                  "point it at the real COLMAP executable (Debian: /usr/bin/colmap)");
    }
    return env;
  }
  std::error_code ec;
  const std::string self = CurrentExecutablePath();
  const auto self_canonical = std::filesystem::canonical(self, ec).string();
  for (const auto& candidate : FindOnPath("colmap")) {
    if (candidate == self || candidate == self_canonical || IsOurFrontEnd(candidate)) continue;
    return candidate;
  }
  THROW_ERROR("The real COLMAP executable was not found: set SALIENTGS_COLMAP_EXE or put "
              "COLMAP 3.8's `colmap` on PATH (Debian: apt-get install colmap)");
}

void CheckColmapOptions(const std::string& command, const std::vector<std::string>& args) {
  std::vector<std::string> names;
  for (const std::string& a : args)
    if (StartsWith(a, "--")) names.push_back(a);
  if (names.empty()) return;
  static std::map<std::string, std::set<std::string>> known_by_command;  // one -h per command and process
  std::set<std::string>& known = known_by_command[command];
  if (known.empty()) {
    const std::string log = (std::filesystem::temp_directory_path() /
                             ("salientgs_colmap_help_" + command + "_" + std::to_string(getpid()) + ".log"))
                                .string();
    SubprocessOptions sub;
    sub.log_path = log;
    sub.env["QT_QPA_PLATFORM"] = "offscreen";
    RunSubprocess({FindRealColmapExecutable(), command, "-h"}, sub);
    for (const std::string& token : Split(ReadTextFile(log), " \t\n", /*skip_empty=*/true))
      if (StartsWith(token, "--")) known.insert(token);
    std::error_code ec;
    std::filesystem::remove(log, ec);
    if (known.empty()) THROW_ERROR("COLMAP's `" << command << " -h` lists no options; is it COLMAP 3.8?");
  }
  for (const std::string& name : names) {
    if (!known.count(name)) {
      THROW_ERROR("option " << name << " is not an option of COLMAP's " << command
                            << " (see `colmap " << command << " -h`)");
    }
  }
}

// Which use_gpu flag a command needs for headless CPU operation.
static std::string GpuFlagFor(const std::string& command) {
  if (command == "feature_extractor" || command == "feature_importer") return "--SiftExtraction.use_gpu";
  if (EndsWith(command, "_matcher") || command == "matches_importer") return "--SiftMatching.use_gpu";
  return "";
}

void RunColmapCommand(const std::string& command, std::vector<std::string> args,
                      const ColmapRunOptions& options) {
  const std::string exe = FindRealColmapExecutable();
  const std::string gpu_flag = GpuFlagFor(command);
  if (!gpu_flag.empty() && std::find(args.begin(), args.end(), gpu_flag) == args.end()) {
    args.push_back(gpu_flag);
    args.push_back(options.use_gpu ? "1" : "0");
  }
  std::vector<std::string> argv = {exe, command};
  argv.insert(argv.end(), args.begin(), args.end());

  SubprocessOptions sub;
  sub.log_path = options.log_path;
  if (sub.log_path.empty()) {
    sub.log_path = (std::filesystem::temp_directory_path() /
                    ("salientgs_colmap_" + command + "_" + std::to_string(getpid()) + ".log"))
                       .string();
  }
  sub.echo = options.echo;
  sub.env["QT_QPA_PLATFORM"] = "offscreen";
  std::string cmdline;
  for (const auto& a : argv) cmdline += (cmdline.empty() ? "" : " ") + a;
  LOG(INFO) << "Running COLMAP: " << cmdline;
  Timer timer;
  const SubprocessResult result = RunSubprocess(argv, sub);
  if (result.exit_code != 0) {
    THROW_ERROR("COLMAP " << command << " failed with exit code " << result.exit_code
                          << " (log: " << result.log_path << "). Its last lines:\n"
                          << result.Tail(15));
  }
  LOG(INFO) << "COLMAP " << command << " finished in " << FormatDuration(timer.ElapsedSeconds());
}

}  // namespace salientgs
