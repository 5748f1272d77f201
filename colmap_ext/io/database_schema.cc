// COLMAP 3.8 database: opening, validating and creating the schema.
#include "colmap_ext/io/database.h"

#include <unistd.h>

#include <cstring>
#include <fstream>
#include <map>
#include <set>

#include "colmap_ext/io/database_internal.h"
#include "colmap_ext/util/file.h"

namespace salientgs {
namespace {

// The DDL of COLMAP 3.8 (src/base/database.cc), byte for byte as
// `colmap database_creator` leaves it in sqlite_master.
const char* const kCreateCameras =
    "CREATE TABLE IF NOT EXISTS cameras"
    "   (camera_id            INTEGER  PRIMARY KEY AUTOINCREMENT  NOT NULL,"
    "    model                INTEGER                             NOT NULL,"
    "    width                INTEGER                             NOT NULL,"
    "    height               INTEGER                             NOT NULL,"
    "    params               BLOB,"
    "    prior_focal_length   INTEGER                             NOT NULL);";
const char* const kCreateImages =
    "CREATE TABLE IF NOT EXISTS images"
    "   (image_id   INTEGER  PRIMARY KEY AUTOINCREMENT  NOT NULL,"
    "    name       TEXT                                NOT NULL UNIQUE,"
    "    camera_id  INTEGER                             NOT NULL,"
    "    prior_qw   REAL,"
    "    prior_qx   REAL,"
    "    prior_qy   REAL,"
    "    prior_qz   REAL,"
    "    prior_tx   REAL,"
    "    prior_ty   REAL,"
    "    prior_tz   REAL,"
    "CONSTRAINT image_id_check CHECK(image_id >= 0 and image_id < 2147483647),"
    "FOREIGN KEY(camera_id) REFERENCES cameras(camera_id));"
    "CREATE UNIQUE INDEX IF NOT EXISTS index_name ON images(name);";
const char* const kCreateKeypoints =
    "CREATE TABLE IF NOT EXISTS keypoints"
    "   (image_id  INTEGER  PRIMARY KEY  NOT NULL,"
    "    rows      INTEGER               NOT NULL,"
    "    cols      INTEGER               NOT NULL,"
    "    data      BLOB,"
    "FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);";
const char* const kCreateDescriptors =
    "CREATE TABLE IF NOT EXISTS descriptors"
    "   (image_id  INTEGER  PRIMARY KEY  NOT NULL,"
    "    rows      INTEGER               NOT NULL,"
    "    cols      INTEGER               NOT NULL,"
    "    data      BLOB,"
    "FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);";
const char* const kCreateMatches =
    "CREATE TABLE IF NOT EXISTS matches"
    "   (pair_id  INTEGER  PRIMARY KEY  NOT NULL,"
    "    rows     INTEGER               NOT NULL,"
    "    cols     INTEGER               NOT NULL,"
    "    data     BLOB);";
const char* const kCreateTwoViewGeometries =
    "CREATE TABLE IF NOT EXISTS two_view_geometries"
    "   (pair_id  INTEGER  PRIMARY KEY  NOT NULL,"
    "    rows     INTEGER               NOT NULL,"
    "    cols     INTEGER               NOT NULL,"
    "    data     BLOB,"
    "    config   INTEGER               NOT NULL,"
    "    F        BLOB,"
    "    E        BLOB,"
    "    H        BLOB,"
    "    qvec     BLOB,"
    "    tvec     BLOB);";

// Columns every 3.8 table must have. The two_view_geometries columns after
// `config` are added by COLMAP itself when missing (older 3.x databases).
const std::map<std::string, std::vector<std::string>>& RequiredColumns() {
  static const std::map<std::string, std::vector<std::string>> columns = {
      {"cameras", {"camera_id", "model", "width", "height", "params", "prior_focal_length"}},
      {"images",
       {"image_id", "name", "camera_id", "prior_qw", "prior_qx", "prior_qy", "prior_qz", "prior_tx",
        "prior_ty", "prior_tz"}},
      {"keypoints", {"image_id", "rows", "cols", "data"}},
      {"descriptors", {"image_id", "rows", "cols", "data"}},
      {"matches", {"pair_id", "rows", "cols", "data"}},
      {"two_view_geometries", {"pair_id", "rows", "cols", "data", "config"}},
  };
  return columns;
}
const std::vector<std::string> kUpgradableGeometryColumns = {"F", "E", "H", "qvec", "tvec"};

void Exec(sqlite3* db, const std::string& path, const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string message = err ? err : sqlite3_errmsg(db);
    sqlite3_free(err);
    THROW_ERROR("Database " << path << ": '" << sql.substr(0, 60) << "' failed: " << message);
  }
}

// Percent-encodes a path for an SQLite "file:" URI.
std::string FileUri(const std::string& path, const std::string& query) {
  std::string uri = "file:";
  for (const char c : path) {
    if (c == '?' || c == '#' || c == '%') {
      char buf[4];
      std::snprintf(buf, sizeof(buf), "%%%02X", static_cast<unsigned char>(c));
      uri += buf;
    } else {
      uri += c;
    }
  }
  return uri + "?" + query;
}

}  // namespace

Database::Database() : impl_(std::make_unique<Impl>()) {}

Database::Database(const std::string& path, bool create, DatabaseAccess access) : Database() {
  Open(path, create, access);
}

Database::~Database() { Close(); }

void Database::Open(const std::string& path, bool create, DatabaseAccess access) {
  Close();
  std::lock_guard<std::recursive_mutex> lock(impl_->mutex);
  if (path.empty()) THROW_ERROR("Database path is empty");
  if (ExistsDir(path)) THROW_ERROR("Database " << path << " is a folder, not a file");
  const bool exists = ExistsFile(path);
  if (!exists && (!create || access == DatabaseAccess::kReadOnly)) THROW_ERROR("Database " << path << " does not exist");
  if (exists) {
    // SQLite only notices a foreign file at the first query; check the magic.
    std::ifstream file(path, std::ios::binary);
    char header[16] = {};
    file.read(header, sizeof(header));
    if (file.gcount() > 0 &&
        (file.gcount() < 16 || std::memcmp(header, "SQLite format 3\0", 16) != 0)) {
      THROW_ERROR("Database " << path << " is not an SQLite database");
    }
  }
  const bool file_writable =
      exists ? ::access(path.c_str(), W_OK) == 0 && ::access(ParentPath(path).c_str(), W_OK) == 0 : true;
  const bool writable = file_writable && access == DatabaseAccess::kReadWrite;
  int rc;
  if (writable) {
    rc = sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  } else if (file_writable) {
    // Read-only by choice: SQLite may still need the -shm of a WAL database next to it.
    rc = sqlite3_open_v2(FileUri(path, "mode=ro").c_str(), &db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
  } else {
    // Read-only share: `immutable` lets SQLite read a WAL database without
    // creating -wal/-shm files next to it.
    rc = sqlite3_open_v2(FileUri(path, "immutable=1").c_str(), &db_,
                         SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
  }
  if (rc != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    THROW_ERROR("Cannot open database " << path << ": " << message);
  }
  path_ = path;
  read_only_ = !writable;
  try {
    sqlite3_extended_result_codes(db_, 1);
    // Another process (COLMAP) may briefly hold the lock.
    sqlite3_busy_timeout(db_, 10000);
    CreateOrCheckSchema(writable);
  } catch (...) {
    Close();
    throw;
  }
}

void Database::CreateOrCheckSchema(bool writable) {
  std::set<std::string> tables;
  {
    sqlite3_stmt* stmt = nullptr;
    const char* sql = "SELECT name FROM sqlite_master WHERE type='table';";
    int rc = sqlite3_prepare_v2(db_, sql, -1, &stmt, nullptr);
    if (rc == SQLITE_OK) {
      while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
        tables.insert(reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0)));
      }
    }
    const int final_rc = sqlite3_finalize(stmt);
    if (rc != SQLITE_DONE || final_rc != SQLITE_OK) {
      const int code = sqlite3_errcode(db_) & 0xFF;
      if (code == SQLITE_NOTADB || code == SQLITE_CORRUPT) {
        THROW_ERROR("Database " << path_ << " is not an SQLite database or is corrupt ("
                                << sqlite3_errmsg(db_) << ")");
      }
      THROW_ERROR("Cannot read the schema of database " << path_ << ": " << sqlite3_errmsg(db_));
    }
  }
  tables.erase("sqlite_sequence");
  if (writable) {
    // As COLMAP: WAL journal, relaxed syncing (NORMAL keeps the file
    // consistent on a crash), foreign keys on.
    Exec(db_, path_, "PRAGMA journal_mode=WAL;");
    Exec(db_, path_, "PRAGMA synchronous=NORMAL;");
    Exec(db_, path_, "PRAGMA temp_store=MEMORY;");
  }
  Exec(db_, path_, "PRAGMA foreign_keys=ON;");

  if (tables.empty()) {
    if (!writable) THROW_ERROR("Database " << path_ << " is empty: it has none of COLMAP's tables");
    for (const char* ddl : {kCreateCameras, kCreateImages, kCreateKeypoints, kCreateDescriptors,
                            kCreateMatches, kCreateTwoViewGeometries}) {
      Exec(db_, path_, ddl);
    }
  } else {
    const bool newer_colmap = tables.count("rigs") || tables.count("frames");
    for (const auto& [table, columns] : RequiredColumns()) {
      if (!tables.count(table)) {
        THROW_ERROR("Database " << path_ << " is not a COLMAP 3.8 database: table '" << table
                                << "' is missing"
                                << (newer_colmap ? " (it looks like a COLMAP 4.x database)" : ""));
      }
      std::set<std::string> have;
      sqlite3_stmt* stmt = nullptr;
      const std::string sql = "PRAGMA table_info(" + table + ");";
      if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK) {
        while (sqlite3_step(stmt) == SQLITE_ROW) {
          have.insert(reinterpret_cast<const char*>(sqlite3_column_text(stmt, 1)));
        }
      }
      sqlite3_finalize(stmt);
      for (const std::string& column : columns) {
        if (!have.count(column)) {
          THROW_ERROR("Database " << path_ << " is not a COLMAP 3.8 database: table '" << table
                                  << "' has no column '" << column << "'"
                                  << (newer_colmap ? " (it looks like a COLMAP 4.x database)" : ""));
        }
      }
      if (table == "two_view_geometries") {
        for (const std::string& column : kUpgradableGeometryColumns) {
          if (have.count(column)) continue;
          if (!writable) {
            THROW_ERROR("Database " << path_ << " lacks two_view_geometries." << column
                                    << " and is read-only, so it cannot be upgraded");
          }
          Exec(db_, path_, "ALTER TABLE two_view_geometries ADD COLUMN " + column + " BLOB;");
        }
      }
    }
    if (writable) Exec(db_, path_, "CREATE UNIQUE INDEX IF NOT EXISTS index_name ON images(name);");
  }
  if (writable) {
    sqlite3_stmt* stmt = nullptr;
    int version = -1;
    if (sqlite3_prepare_v2(db_, "PRAGMA user_version;", -1, &stmt, nullptr) == SQLITE_OK &&
        sqlite3_step(stmt) == SQLITE_ROW) {
      version = sqlite3_column_int(stmt, 0);
    }
    sqlite3_finalize(stmt);
    if (version != kSchemaVersion) {
      Exec(db_, path_, "PRAGMA user_version = " + std::to_string(kSchemaVersion) + ";");
    }
  }
}

void Database::Close() {
  if (!impl_) return;
  std::lock_guard<std::recursive_mutex> lock(impl_->mutex);
  for (auto& [sql, stmt] : impl_->statements) sqlite3_finalize(stmt);
  impl_->statements.clear();
  if (db_ != nullptr) {
    sqlite3_close_v2(db_);
    db_ = nullptr;
  }
  read_only_ = false;
}

}  // namespace salientgs
