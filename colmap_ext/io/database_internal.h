// Internals shared by database.cc and database_features.cc: the prepared
// statement cache and typed blob helpers. Not for use outside colmap_ext/io.
#pragma once

#include <sqlite3.h>

#include <cstring>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "colmap_ext/io/database.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

struct Database::Impl {
  std::recursive_mutex mutex;
  std::unordered_map<std::string, sqlite3_stmt*> statements;
};

namespace internal {

// A cached prepared statement, reset and unbound when the scope ends.
class Statement {
 public:
  Statement(sqlite3* db, Database::Impl* impl, const std::string& db_path, const char* sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  void BindInt64(int idx, int64_t v);
  void BindDouble(int idx, double v);  // NaN -> NULL (as SQLite does)
  void BindText(int idx, const std::string& v);
  void BindNull(int idx);
  // Binds `bytes` bytes at `data` (kept by pointer unless copy); an empty
  // blob is bound as NULL (as COLMAP).
  void BindBlob(int idx, const void* data, size_t bytes, bool copy = false);

  // Steps once: true for a row, false when done; throws on an SQLite error.
  bool Step();
  // Steps until done (for statements without result rows).
  void Run();

  bool IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  int64_t ColumnInt64(int col) const;  // throws unless the column is an integer
  double ColumnDouble(int col) const { return sqlite3_column_double(stmt_, col); }
  std::string ColumnText(int col) const;
  // Blob bytes (empty for NULL); throws when the column is neither.
  std::string ColumnBlob(int col, const char* what) const;

  [[noreturn]] void Fail(const std::string& what) const;

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  const std::string& db_path_;
  const char* sql_;
};

// Checks a blob of `rows` x `cols` elements of `element_size` bytes (COLMAP
// CHECKs the same) and throws naming the database, table, id and sizes.
void CheckBlobSize(const std::string& db_path, const char* table, const std::string& row_name,
                   int64_t rows, int64_t cols, size_t element_size, size_t num_bytes);

}  // namespace internal
}  // namespace salientgs
