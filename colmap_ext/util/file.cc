#include "colmap_ext/util/file.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "colmap_ext/util/logging.h"

namespace fs = std::filesystem;

namespace salientgs {

bool ExistsFile(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

bool ExistsDir(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec);
}

void RequireFile(const std::string& path, const std::string& what) {
  if (path.empty()) THROW_ERROR(what << ": no path given");
  if (!ExistsFile(path)) THROW_ERROR(what << " " << path << " does not exist or is not a file");
  std::ifstream f(path, std::ios::binary);
  if (!f) THROW_ERROR(what << " " << path << " cannot be read");
}

void RequireDir(const std::string& path, const std::string& what) {
  if (path.empty()) THROW_ERROR(what << ": no path given");
  if (!ExistsDir(path)) THROW_ERROR(what << " " << path << " does not exist or is not a folder");
}

void CreateDirIfNotExists(const std::string& path) {
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec && !ExistsDir(path)) THROW_ERROR("Cannot create folder " << path << ": " << ec.message());
}

std::string JoinPaths(const std::string& a, const std::string& b) {
  return (fs::path(a) / fs::path(b)).string();
}

std::string ParentPath(const std::string& path) {
  const std::string parent = fs::path(path).parent_path().string();
  return parent.empty() ? "." : parent;
}

std::string FileName(const std::string& path) { return fs::path(path).filename().string(); }

std::vector<std::string> ListFileNames(const std::string& dir) {
  RequireDir(dir, "Folder");
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file()) names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string ReadTextFile(const std::string& path) {
  RequireFile(path, "File");
  std::ifstream f(path, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string TemporarySiblingPath(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
  std::ostringstream name;
  std::string base = fs::path(path).filename().string();
  if (base.empty()) base = "out";
  name << "." << base << ".tmp." << getpid() << "." << counter++ << "." << (now % 1000000);
  return (fs::path(path).parent_path() / name.str()).string();
}

void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string&)>& write) {
  const std::string parent = ParentPath(path);
  if (!ExistsDir(parent)) THROW_ERROR("Cannot write " << path << ": folder " << parent << " does not exist");
  const std::string tmp = TemporarySiblingPath(path);
  try {
    write(tmp);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    THROW_ERROR("Cannot move the written file into place at " << path << ": " << ec.message());
  }
}

void MoveDirIntoPlace(const std::string& filled, const std::string& dir) {
  std::string clean = dir;
  while (clean.size() > 1 && clean.back() == '/') clean.pop_back();
  std::error_code ec;
  if (ExistsDir(clean)) {
    const std::string old = TemporarySiblingPath(clean + ".old");
    fs::rename(clean, old, ec);
    if (ec) THROW_ERROR("Cannot replace folder " << clean << ": " << ec.message());
    fs::rename(filled, clean, ec);
    if (ec) {
      std::error_code ec2;
      fs::rename(old, clean, ec2);  // restore the previous output
      THROW_ERROR("Cannot move the written folder " << filled << " into place at " << clean << ": " << ec.message());
    }
    fs::remove_all(old, ec);
  } else {
    fs::rename(filled, clean, ec);
    if (ec) THROW_ERROR("Cannot move the written folder " << filled << " into place at " << clean << ": " << ec.message());
  }
}

void WriteDirAtomically(const std::string& dir,
                        const std::function<void(const std::string&)>& write) {
  std::string clean = dir;
  while (clean.size() > 1 && clean.back() == '/') clean.pop_back();
  CreateDirIfNotExists(ParentPath(clean));
  const std::string tmp = TemporarySiblingPath(clean);
  std::error_code ec;
  fs::create_directories(tmp, ec);
  if (ec) THROW_ERROR("Cannot create temporary folder " << tmp << ": " << ec.message());
  try {
    write(tmp);
    MoveDirIntoPlace(tmp, clean);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

}  // namespace salientgs
