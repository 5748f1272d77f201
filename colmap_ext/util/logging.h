// Error tiers (as COLMAP): CHECK_OPTION_* logs and returns false from Check();
// THROW_CHECK_* throws salientgs::Error carrying [file:line]; commands catch at
// their boundary, print the message and exit non-zero. Library code never aborts.
#pragma once

#include <glog/logging.h>

#include <sstream>
#include <stdexcept>
#include <string>

namespace salientgs {

// The one exception type of the product. `what()` is a user-facing message.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

namespace internal {
[[noreturn]] void ThrowError(const char* file, int line, const std::string& message);
// A failed THROW_CHECK*: the user reads `message` alone (a sentence) when there is one; the
// expression goes to the log (verbose level 1). Without a message the expression is all there is
// to say (a broken internal invariant), so it is the message.
[[noreturn]] void ThrowCheckError(const char* file, int line, const char* expression, const std::string& message);
std::string Basename(const char* path);
}  // namespace internal

}  // namespace salientgs

// Throws salientgs::Error with the streamed message, e.g.
//   THROW_ERROR("Cannot open " << path << ": " << reason);
#define THROW_ERROR(stream_expr)                                      \
  do {                                                                \
    std::ostringstream salientgs_oss_;                                \
    salientgs_oss_ << stream_expr;                                    \
    ::salientgs::internal::ThrowError(__FILE__, __LINE__, salientgs_oss_.str()); \
  } while (0)

#define THROW_CHECK_MSG(cond, stream_expr)                                              \
  do {                                                                                  \
    if (!(cond)) {                                                                      \
      std::ostringstream salientgs_oss_;                                                \
      salientgs_oss_ << stream_expr;                                                    \
      ::salientgs::internal::ThrowCheckError(__FILE__, __LINE__, #cond, salientgs_oss_.str()); \
    }                                                                                   \
  } while (0)
#define THROW_CHECK(cond) THROW_CHECK_MSG(cond, "")
// Internal invariants between two values: the expression and both values are the message.
#define THROW_CHECK_OP(a, op, b)                                                        \
  do {                                                                                  \
    if (!((a)op(b))) {                                                                  \
      std::ostringstream salientgs_oss_;                                                \
      salientgs_oss_ << #a " " #op " " #b " (" << (a) << " vs " << (b) << ")";          \
      ::salientgs::internal::ThrowCheckError(__FILE__, __LINE__, salientgs_oss_.str().c_str(), ""); \
    }                                                                                   \
  } while (0)
#define THROW_CHECK_EQ(a, b) THROW_CHECK_OP(a, ==, b)
#define THROW_CHECK_NE(a, b) THROW_CHECK_OP(a, !=, b)
#define THROW_CHECK_LT(a, b) THROW_CHECK_OP(a, <, b)
#define THROW_CHECK_LE(a, b) THROW_CHECK_OP(a, <=, b)
#define THROW_CHECK_GT(a, b) THROW_CHECK_OP(a, >, b)
#define THROW_CHECK_GE(a, b) THROW_CHECK_OP(a, >=, b)

// For option structs' Check(): log which option is wrong and return false.
#define CHECK_OPTION_IMPL(cond, name_expr, detail)                 \
  if (!(cond)) {                                                   \
    LOG(ERROR) << "Invalid option " << name_expr << ": " << detail; \
    VLOG(1) << "(failed: " << #cond << ")";                        \
    return false;                                                  \
  }
#define CHECK_OPTION(option, cond) CHECK_OPTION_IMPL(cond, #option, "value " << (option))
#define CHECK_OPTION_GT(option, v) CHECK_OPTION_IMPL((option) > (v), #option, (option) << " must be > " << (v))
#define CHECK_OPTION_GE(option, v) CHECK_OPTION_IMPL((option) >= (v), #option, (option) << " must be >= " << (v))
#define CHECK_OPTION_LT(option, v) CHECK_OPTION_IMPL((option) < (v), #option, (option) << " must be < " << (v))
#define CHECK_OPTION_LE(option, v) CHECK_OPTION_IMPL((option) <= (v), #option, (option) << " must be <= " << (v))
