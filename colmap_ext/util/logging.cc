#include "colmap_ext/util/logging.h"

#include <cstring>

namespace salientgs {
namespace internal {

std::string Basename(const char* path) {
  const char* slash = std::strrchr(path, '/');
  return slash ? slash + 1 : path;
}

void ThrowError(const char* file, int line, const std::string& message) {
  // VLOG keeps the source location for developers; the message stays user-facing.
  VLOG(1) << "Error raised at " << Basename(file) << ":" << line;
  throw Error(message);
}

}  // namespace internal
}  // namespace salientgs
