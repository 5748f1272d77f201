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

void ThrowCheckError(const char* file, int line, const char* expression, const std::string& message) {
  VLOG(1) << "Check failed at " << Basename(file) << ":" << line << ": " << expression;
  throw Error(message.empty() ? std::string("internal check failed: ") + expression : message);
}

}  // namespace internal
}  // namespace salientgs
