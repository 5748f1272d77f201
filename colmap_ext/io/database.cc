// COLMAP 3.8 database: pair ids, counts, cameras, images, transactions.
// Schema and opening: database_schema.cc; features and matches:
// database_features.cc.
#include "colmap_ext/io/database.h"

#include <cmath>
#include <cstring>

#include "colmap_ext/io/database_internal.h"

namespace salientgs {

using internal::Statement;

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
