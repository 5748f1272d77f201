// COLMAP 3.8 database: open/validate/create the schema, cameras, images,
// counts, pair ids and transactions. Features and matches: database_features.cc.
#include "colmap_ext/io/database.h"

#include <unistd.h>

#include <cmath>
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

using internal::Statement;

Database::Database() : impl_(std::make_unique<Impl>()) {}

Database::Database(const std::string& path, bool create) : Database() { Open(path, create); }

Database::~Database() { Close(); }

void Database::Open(const std::string& path, bool create) {
  Close();
  std::lock_guard<std::recursive_mutex> lock(impl_->mutex);
  if (path.empty()) THROW_ERROR("Database path is empty");
  if (ExistsDir(path)) THROW_ERROR("Database " << path << " is a folder, not a file");
  const bool exists = ExistsFile(path);
  if (!exists && !create) THROW_ERROR("Database " << path << " does not exist");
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
  const bool writable =
      exists ? access(path.c_str(), W_OK) == 0 && access(ParentPath(path).c_str(), W_OK) == 0
             : true;
  int rc;
  if (writable) {
    rc = sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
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
    if (!writable) THROW_ERROR("Database " << path_ << " is empty and read-only");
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

image_pair_t Database::ImagePairToPairId(image_t image_id1, image_t image_id2) {
  if (image_id1 >= kMaxNumImages || image_id2 >= kMaxNumImages) {
    THROW_ERROR("Image ids must be < " << kMaxNumImages << ", got " << image_id1 << " and "
                                       << image_id2);
  }
  if (SwapImagePair(image_id1, image_id2)) std::swap(image_id1, image_id2);
  return kMaxNumImages * image_id1 + image_id2;
}

std::pair<image_t, image_t> Database::PairIdToImagePair(image_pair_t pair_id) {
  const image_t image_id2 = static_cast<image_t>(pair_id % kMaxNumImages);
  const image_t image_id1 = static_cast<image_t>((pair_id - image_id2) / kMaxNumImages);
  return {image_id1, image_id2};
}

namespace {

size_t QueryCount(sqlite3* db, Database::Impl* impl, const std::string& path, const char* sql) {
  Statement stmt(db, impl, path, sql);
  if (!stmt.Step() || stmt.IsNull(0)) return 0;
  const int64_t n = stmt.ColumnInt64(0);
  return n < 0 ? 0 : static_cast<size_t>(n);
}

bool QueryExists(sqlite3* db, Database::Impl* impl, const std::string& path, const char* sql,
                 int64_t id) {
  Statement stmt(db, impl, path, sql);
  stmt.BindInt64(1, id);
  return stmt.Step();
}

}  // namespace

#define SALIENTGS_DB_LOCK() std::lock_guard<std::recursive_mutex> salientgs_db_lock_(impl_->mutex)

size_t Database::NumCameras() const {
  SALIENTGS_DB_LOCK();
  return QueryCount(db_, impl_.get(), path_, "SELECT COUNT(*) FROM cameras;");
}
size_t Database::NumImages() const {
  SALIENTGS_DB_LOCK();
  return QueryCount(db_, impl_.get(), path_, "SELECT COUNT(*) FROM images;");
}
size_t Database::NumKeypoints() const {
  SALIENTGS_DB_LOCK();
  return QueryCount(db_, impl_.get(), path_, "SELECT SUM(rows) FROM keypoints;");
}
size_t Database::NumDescriptors() const {
  SALIENTGS_DB_LOCK();
  return QueryCount(db_, impl_.get(), path_, "SELECT SUM(rows) FROM descriptors;");
}
size_t Database::NumMatchedPairs() const {
  SALIENTGS_DB_LOCK();
  return QueryCount(db_, impl_.get(), path_, "SELECT COUNT(*) FROM matches;");
}
size_t Database::NumVerifiedPairs() const {
  SALIENTGS_DB_LOCK();
  return QueryCount(db_, impl_.get(), path_, "SELECT COUNT(*) FROM two_view_geometries WHERE rows > 0;");
}

bool Database::ExistsCamera(camera_t camera_id) const {
  SALIENTGS_DB_LOCK();
  return QueryExists(db_, impl_.get(), path_, "SELECT 1 FROM cameras WHERE camera_id = ?;", camera_id);
}
bool Database::ExistsImage(image_t image_id) const {
  SALIENTGS_DB_LOCK();
  return QueryExists(db_, impl_.get(), path_, "SELECT 1 FROM images WHERE image_id = ?;", image_id);
}
bool Database::ExistsImageWithName(const std::string& name) const {
  SALIENTGS_DB_LOCK();
  Statement stmt(db_, impl_.get(), path_, "SELECT 1 FROM images WHERE name = ?;");
  stmt.BindText(1, name);
  return stmt.Step();
}
bool Database::ExistsKeypoints(image_t image_id) const {
  SALIENTGS_DB_LOCK();
  return QueryExists(db_, impl_.get(), path_, "SELECT 1 FROM keypoints WHERE image_id = ?;", image_id);
}
bool Database::ExistsDescriptors(image_t image_id) const {
  SALIENTGS_DB_LOCK();
  return QueryExists(db_, impl_.get(), path_, "SELECT 1 FROM descriptors WHERE image_id = ?;", image_id);
}
bool Database::ExistsMatches(image_t image_id1, image_t image_id2) const {
  SALIENTGS_DB_LOCK();
  return QueryExists(db_, impl_.get(), path_, "SELECT 1 FROM matches WHERE pair_id = ?;",
                     static_cast<int64_t>(ImagePairToPairId(image_id1, image_id2)));
}
bool Database::ExistsTwoViewGeometry(image_t image_id1, image_t image_id2) const {
  SALIENTGS_DB_LOCK();
  return QueryExists(db_, impl_.get(), path_, "SELECT 1 FROM two_view_geometries WHERE pair_id = ?;",
                     static_cast<int64_t>(ImagePairToPairId(image_id1, image_id2)));
}

namespace {

const char* const kCameraColumns = "camera_id, model, width, height, params, prior_focal_length";

Camera CameraFromRow(const Statement& stmt, const std::string& path) {
  Camera camera;
  const int64_t id = stmt.ColumnInt64(0);
  if (id < 0 || id > 0xFFFFFFFFll) THROW_ERROR("Database " << path << ": camera id " << id << " is out of range");
  camera.camera_id = static_cast<camera_t>(id);
  const int64_t model = stmt.ColumnInt64(1);
  if (!ExistsCameraModelWithId(static_cast<int>(model)) || model != static_cast<int>(model)) {
    THROW_ERROR("Database " << path << ": camera " << id << " has unknown camera model id " << model
                            << " (COLMAP 3.8 knows ids 0-10)");
  }
  camera.model_id = static_cast<CameraModelId>(model);
  const int64_t width = stmt.ColumnInt64(2), height = stmt.ColumnInt64(3);
  if (width <= 0 || height <= 0) {
    THROW_ERROR("Database " << path << ": camera " << id << " has a bad size " << width << "x" << height);
  }
  camera.width = width;
  camera.height = height;
  const std::string blob = stmt.ColumnBlob(4, "cameras.params");
  const size_t num_params = CameraModelNumParams(camera.model_id);
  if (blob.size() != num_params * sizeof(double)) {
    THROW_ERROR("Database " << path << ": camera " << id << " (" << CameraModelName(camera.model_id)
                            << ") has a params blob of " << blob.size() << " bytes, expected "
                            << num_params << " doubles (" << num_params * sizeof(double) << " bytes)");
  }
  camera.params.resize(num_params);
  std::memcpy(camera.params.data(), blob.data(), blob.size());
  camera.has_prior_focal_length = stmt.ColumnInt64(5) != 0;
  return camera;
}

const char* const kImageColumns =
    "image_id, name, camera_id, prior_qw, prior_qx, prior_qy, prior_qz, prior_tx, prior_ty, prior_tz";

Image ImageFromRow(const Statement& stmt, const std::string& path) {
  Image image;
  const int64_t id = stmt.ColumnInt64(0);
  if (id < 0 || id >= static_cast<int64_t>(kMaxNumImages)) {
    THROW_ERROR("Database " << path << ": image id " << id << " is out of range");
  }
  image.image_id = static_cast<image_t>(id);
  image.name = stmt.ColumnText(1);
  const int64_t camera_id = stmt.ColumnInt64(2);
  if (camera_id < 0 || camera_id > 0xFFFFFFFFll) {
    THROW_ERROR("Database " << path << ": image " << id << " has an out-of-range camera id " << camera_id);
  }
  image.camera_id = static_cast<camera_t>(camera_id);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < 4; ++k) image.prior_qvec(k) = stmt.IsNull(3 + k) ? nan : stmt.ColumnDouble(3 + k);
  for (int k = 0; k < 3; ++k) image.prior_tvec(k) = stmt.IsNull(7 + k) ? nan : stmt.ColumnDouble(7 + k);
  return image;
}

}  // namespace

Camera Database::ReadCamera(camera_t camera_id) const {
  SALIENTGS_DB_LOCK();
  static const std::string sql = std::string("SELECT ") + kCameraColumns + " FROM cameras WHERE camera_id = ?;";
  Statement stmt(db_, impl_.get(), path_, sql.c_str());
  stmt.BindInt64(1, camera_id);
  if (!stmt.Step()) THROW_ERROR("Database " << path_ << " has no camera with id " << camera_id);
  return CameraFromRow(stmt, path_);
}

std::vector<Camera> Database::ReadAllCameras() const {
  SALIENTGS_DB_LOCK();
  static const std::string sql = std::string("SELECT ") + kCameraColumns + " FROM cameras;";
  Statement stmt(db_, impl_.get(), path_, sql.c_str());
  std::vector<Camera> cameras;
  while (stmt.Step()) cameras.push_back(CameraFromRow(stmt, path_));
  return cameras;
}

Image Database::ReadImage(image_t image_id) const {
  SALIENTGS_DB_LOCK();
  static const std::string sql = std::string("SELECT ") + kImageColumns + " FROM images WHERE image_id = ?;";
  Statement stmt(db_, impl_.get(), path_, sql.c_str());
  stmt.BindInt64(1, image_id);
  if (!stmt.Step()) THROW_ERROR("Database " << path_ << " has no image with id " << image_id);
  return ImageFromRow(stmt, path_);
}

Image Database::ReadImageWithName(const std::string& name) const {
  SALIENTGS_DB_LOCK();
  static const std::string sql = std::string("SELECT ") + kImageColumns + " FROM images WHERE name = ?;";
  Statement stmt(db_, impl_.get(), path_, sql.c_str());
  stmt.BindText(1, name);
  if (!stmt.Step()) THROW_ERROR("Database " << path_ << " has no image named '" << name << "'");
  return ImageFromRow(stmt, path_);
}

std::vector<Image> Database::ReadAllImages() const {
  SALIENTGS_DB_LOCK();
  static const std::string sql = std::string("SELECT ") + kImageColumns + " FROM images;";
  Statement stmt(db_, impl_.get(), path_, sql.c_str());
  std::vector<Image> images;
  while (stmt.Step()) images.push_back(ImageFromRow(stmt, path_));
  return images;
}

namespace {

void CheckCameraForWrite(const Camera& camera, const std::string& path) {
  try {
    camera.Verify();
  } catch (const Error& e) {
    THROW_ERROR("Cannot write camera to database " << path << ": " << e.what());
  }
}

void BindImage(Statement* stmt, const Image& image, int first) {
  stmt->BindText(first, image.name);
  stmt->BindInt64(first + 1, image.camera_id);
  for (int k = 0; k < 4; ++k) stmt->BindDouble(first + 2 + k, image.prior_qvec(k));
  for (int k = 0; k < 3; ++k) stmt->BindDouble(first + 6 + k, image.prior_tvec(k));
}

}  // namespace

camera_t Database::WriteCamera(const Camera& camera, bool use_id) {
  SALIENTGS_DB_LOCK();
  CheckCameraForWrite(camera, path_);
  Statement stmt(db_, impl_.get(), path_,
                 "INSERT INTO cameras(camera_id, model, width, height, params, prior_focal_length) "
                 "VALUES(?, ?, ?, ?, ?, ?);");
  if (use_id) {
    stmt.BindInt64(1, camera.camera_id);
  } else {
    stmt.BindNull(1);
  }
  stmt.BindInt64(2, static_cast<int>(camera.model_id));
  stmt.BindInt64(3, static_cast<int64_t>(camera.width));
  stmt.BindInt64(4, static_cast<int64_t>(camera.height));
  stmt.BindBlob(5, camera.params.data(), camera.params.size() * sizeof(double));
  stmt.BindInt64(6, camera.has_prior_focal_length ? 1 : 0);
  stmt.Run();
  return static_cast<camera_t>(sqlite3_last_insert_rowid(db_));
}

image_t Database::WriteImage(const Image& image, bool use_id) {
  SALIENTGS_DB_LOCK();
  if (image.name.empty()) THROW_ERROR("Cannot write an image without a name to database " << path_);
  Statement stmt(db_, impl_.get(), path_,
                 "INSERT INTO images(image_id, name, camera_id, prior_qw, prior_qx, prior_qy, "
                 "prior_qz, prior_tx, prior_ty, prior_tz) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?);");
  if (use_id) {
    stmt.BindInt64(1, image.image_id);
  } else {
    stmt.BindNull(1);
  }
  BindImage(&stmt, image, 2);
  stmt.Run();
  return static_cast<image_t>(sqlite3_last_insert_rowid(db_));
}

void Database::UpdateCamera(const Camera& camera) {
  SALIENTGS_DB_LOCK();
  CheckCameraForWrite(camera, path_);
  Statement stmt(db_, impl_.get(), path_,
                 "UPDATE cameras SET model=?, width=?, height=?, params=?, prior_focal_length=? "
                 "WHERE camera_id=?;");
  stmt.BindInt64(1, static_cast<int>(camera.model_id));
  stmt.BindInt64(2, static_cast<int64_t>(camera.width));
  stmt.BindInt64(3, static_cast<int64_t>(camera.height));
  stmt.BindBlob(4, camera.params.data(), camera.params.size() * sizeof(double));
  stmt.BindInt64(5, camera.has_prior_focal_length ? 1 : 0);
  stmt.BindInt64(6, camera.camera_id);
  stmt.Run();
  if (sqlite3_changes(db_) == 0) THROW_ERROR("Database " << path_ << " has no camera with id " << camera.camera_id);
}

void Database::UpdateImage(const Image& image) {
  SALIENTGS_DB_LOCK();
  Statement stmt(db_, impl_.get(), path_,
                 "UPDATE images SET name=?, camera_id=?, prior_qw=?, prior_qx=?, prior_qy=?, "
                 "prior_qz=?, prior_tx=?, prior_ty=?, prior_tz=? WHERE image_id=?;");
  BindImage(&stmt, image, 1);
  stmt.BindInt64(10, image.image_id);
  stmt.Run();
  if (sqlite3_changes(db_) == 0) THROW_ERROR("Database " << path_ << " has no image with id " << image.image_id);
}

void Database::BeginTransaction() {
  SALIENTGS_DB_LOCK();
  Statement(db_, impl_.get(), path_, "BEGIN TRANSACTION;").Run();
}
void Database::CommitTransaction() {
  SALIENTGS_DB_LOCK();
  Statement(db_, impl_.get(), path_, "COMMIT;").Run();
}
void Database::RollbackTransaction() {
  SALIENTGS_DB_LOCK();
  Statement(db_, impl_.get(), path_, "ROLLBACK;").Run();
}

DatabaseTransaction::DatabaseTransaction(Database* database) : database_(database) {
  database_->BeginTransaction();
}

DatabaseTransaction::~DatabaseTransaction() {
  if (done_) return;
  try {
    database_->RollbackTransaction();
  } catch (const std::exception& e) {
    LOG(ERROR) << "Rolling back a transaction on " << database_->Path() << " failed: " << e.what();
  }
}

void DatabaseTransaction::Commit() {
  if (done_) THROW_ERROR("Transaction on " << database_->Path() << " was already committed");
  database_->CommitTransaction();
  done_ = true;
}

}  // namespace salientgs
