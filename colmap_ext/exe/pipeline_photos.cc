#include "colmap_ext/exe/pipeline_photos.h"

#include <algorithm>
#include <filesystem>
#include <functional>
#include <set>
#include <sstream>

#include "colmap_ext/io/database.h"
#include "colmap_ext/util/bitmap.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"

namespace fs = std::filesystem;

namespace salientgs {

const std::vector<std::string> kWorkspaceOutputFolders = {"sparse", "undistorted", "gs", "gs.partial", "report_files"};

namespace {

bool HasImageExtension(const std::string& name) {
  const std::string lower = ToLower(name);
  for (const char* ext : {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".tga", ".ppm", ".pgm", ".gif",
                          ".webp"}) {
    if (EndsWith(lower, ext)) return true;
  }
  return false;
}

fs::path Canonical(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path), ec);
  return ec ? fs::absolute(path).lexically_normal() : p;
}

bool IsInside(const fs::path& inner, const fs::path& outer) {
  const auto [o, i] = std::mismatch(outer.begin(), outer.end(), inner.begin(), inner.end());
  return o == outer.end();
}

}  // namespace

bool WorkspaceInsideImages(const std::string& image_path, const std::string& workspace_path) {
  return IsInside(Canonical(workspace_path), Canonical(image_path));
}

std::vector<std::string> ListInputPhotos(const std::string& image_path, const std::string& workspace_path) {
  const fs::path root = Canonical(image_path);
  const fs::path ws = Canonical(workspace_path);
  const bool inside = IsInside(ws, root);
  std::vector<std::string> photos;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(root, fs::directory_options::skip_permission_denied, ec);
       it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) break;
    const fs::path& p = it->path();
    const std::string name = p.filename().string();
    const bool hidden = !name.empty() && name[0] == '.';
    if (it->is_directory(ec)) {
      const bool ours = inside && p.parent_path() == ws &&
                        std::find(kWorkspaceOutputFolders.begin(), kWorkspaceOutputFolders.end(), name) !=
                            kWorkspaceOutputFolders.end();
      if (hidden || ours) it.disable_recursion_pending();
      continue;
    }
    if (hidden || !it->is_regular_file(ec) || !HasImageExtension(name)) continue;
    photos.push_back(p.lexically_relative(root).generic_string());
  }
  std::sort(photos.begin(), photos.end());
  return photos;
}

std::string PhotoListFingerprint(const std::string& image_path, const std::vector<std::string>& photos) {
  std::ostringstream ss;
  for (const std::string& name : photos) {
    std::error_code ec;
    const fs::path p = fs::path(image_path) / name;
    ss << name << ' ' << fs::file_size(p, ec) << ' ' << fs::last_write_time(p, ec).time_since_epoch().count() << '\n';
  }
  return std::to_string(std::hash<std::string>{}(ss.str()));
}

bool PhotosShareOneSize(const std::string& image_path, const std::vector<std::string>& photos) {
  bool have_first = false;
  BitmapSize first;
  for (const std::string& name : photos) {
    BitmapSize size;
    try {
      size = ReadBitmapSize(JoinPaths(image_path, name));
    } catch (const Error&) {
      continue;  // COLMAP skips it; PhotosMissingFromDatabase reports it
    }
    if (!have_first) {
      first = size;
      have_first = true;
    } else if (size.width != first.width || size.height != first.height) {
      return false;
    }
  }
  return have_first;
}

std::vector<std::string> PhotosMissingFromDatabase(const std::string& database_path,
                                                   const std::vector<std::string>& photos) {
  const Database db(database_path, /*create=*/false, DatabaseAccess::kReadOnly);
  std::set<std::string> names;
  for (const auto& image : db.ReadAllImages()) names.insert(image.name);
  std::vector<std::string> missing;
  for (const std::string& name : photos)
    if (!names.count(name)) missing.push_back(name);
  return missing;
}

}  // namespace salientgs
