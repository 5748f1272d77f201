// The prepared-statement wrapper and blob checks of the database layer.
#include <cmath>
#include <limits>

#include "colmap_ext/io/database_internal.h"

namespace salientgs {

namespace internal {

Statement::Statement(sqlite3* db, Database::Impl* impl, const std::string& db_path, const char* sql)
    : db_(db), db_path_(db_path), sql_(sql) {
  if (db == nullptr) THROW_ERROR("Database is not open");
  auto it = impl->statements.find(sql);
  if (it == impl->statements.end()) {
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr) != SQLITE_OK) Fail("cannot prepare");
    it = impl->statements.emplace(sql, stmt).first;
  }
  stmt_ = it->second;
}

Statement::~Statement() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

void Statement::Fail(const std::string& what) const {
  THROW_ERROR("Database " << db_path_ << ": " << what << " (" << sqlite3_errmsg(db_) << ") in '"
                          << std::string(sql_).substr(0, 80) << "'");
}

void Statement::BindInt64(int idx, int64_t v) {
  if (sqlite3_bind_int64(stmt_, idx, v) != SQLITE_OK) Fail("cannot bind");
}
void Statement::BindDouble(int idx, double v) {
  if (std::isnan(v)) return BindNull(idx);
  if (sqlite3_bind_double(stmt_, idx, v) != SQLITE_OK) Fail("cannot bind");
}
void Statement::BindText(int idx, const std::string& v) {
  if (sqlite3_bind_text(stmt_, idx, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT) != SQLITE_OK) {
    Fail("cannot bind");
  }
}
void Statement::BindNull(int idx) {
  if (sqlite3_bind_null(stmt_, idx) != SQLITE_OK) Fail("cannot bind");
}
void Statement::BindBlob(int idx, const void* data, size_t bytes, bool copy) {
  if (bytes == 0) return BindNull(idx);
  if (bytes > static_cast<size_t>(std::numeric_limits<int>::max())) Fail("blob too large");
  if (sqlite3_bind_blob(stmt_, idx, data, static_cast<int>(bytes),
                        copy ? SQLITE_TRANSIENT : SQLITE_STATIC) != SQLITE_OK) {
    Fail("cannot bind");
  }
}

bool Statement::Step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  Fail("statement failed");
}

void Statement::Run() {
  while (Step()) {
  }
}

int64_t Statement::ColumnInt64(int col) const {
  if (sqlite3_column_type(stmt_, col) != SQLITE_INTEGER) {
    Fail("column " + std::string(sqlite3_column_name(stmt_, col)) + " is not an integer");
  }
  return sqlite3_column_int64(stmt_, col);
}

std::string Statement::ColumnText(int col) const {
  const unsigned char* text = sqlite3_column_text(stmt_, col);
  return text ? std::string(reinterpret_cast<const char*>(text), sqlite3_column_bytes(stmt_, col)) : "";
}

std::string Statement::ColumnBlob(int col, const char* what) const {
  const int type = sqlite3_column_type(stmt_, col);
  if (type == SQLITE_NULL) return {};
  if (type != SQLITE_BLOB) Fail(std::string(what) + " is not a blob");
  const void* data = sqlite3_column_blob(stmt_, col);
  const int bytes = sqlite3_column_bytes(stmt_, col);
  return data ? std::string(static_cast<const char*>(data), bytes) : std::string();
}

void CheckBlobSize(const std::string& db_path, const char* table, const std::string& row_name,
                   int64_t rows, int64_t cols, size_t element_size, size_t num_bytes) {
  if (rows < 0 || cols < 0) {
    THROW_ERROR("Database " << db_path << ": " << table << " row of " << row_name
                            << " has a negative shape " << rows << "x" << cols);
  }
  // rows and cols come from the file: guard the product against overflow.
  const unsigned __int128 expected = static_cast<unsigned __int128>(rows) * cols * element_size;
  if (expected != num_bytes) {
    THROW_ERROR("Database " << db_path << ": " << table << " blob of " << row_name << " has "
                            << num_bytes << " bytes, but rows x cols = " << rows << " x " << cols
                            << " needs " << static_cast<uint64_t>(expected));
  }
}

}  // namespace internal

}  // namespace salientgs
