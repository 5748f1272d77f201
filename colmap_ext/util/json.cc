#include "colmap_ext/util/json.h"

#include <cmath>
#include <fstream>
#include <limits>

#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

Json JsonNumber(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

void WriteJsonFile(const std::string& path, const Json& value) {
  const std::string text = value.dump(2) + "\n";
  WriteFileAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) THROW_ERROR("Cannot open " << tmp << " for writing");
    out << text;
    out.close();
    if (!out) THROW_ERROR("Cannot write " << path << " (disk full?)");
  });
}

Json ReadJsonFile(const std::string& path) {
  if (!ExistsFile(path)) THROW_ERROR(path << " does not exist");
  try {
    return Json::parse(ReadTextFile(path));
  } catch (const Json::exception& e) {
    THROW_ERROR(path << " is not valid JSON: " << e.what());
  }
}

double JsonNumberOr(const Json& object, const std::string& key) {
  if (!object.is_object()) return std::numeric_limits<double>::quiet_NaN();
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number()) return std::numeric_limits<double>::quiet_NaN();
  return it->get<double>();
}

}  // namespace salientgs
