// COLMAP 3.8 database: keypoints, descriptors, matches, two-view geometries.
// Blobs are raw little-endian row-major arrays whose size must equal
// rows x cols x element size; pairs are stored smaller-id-first.
#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <unordered_map>
#include <utility>

#include "colmap_ext/io/database.h"
#include "colmap_ext/io/database_internal.h"

namespace salientgs {

using internal::CheckBlobSize;
using internal::Statement;

#define SALIENTGS_DB_LOCK() std::lock_guard<std::recursive_mutex> salientgs_db_lock_(impl_->mutex)

namespace {

std::string ImageRowName(image_t image_id) { return "image " + std::to_string(image_id); }

std::string PairRowName(image_pair_t pair_id) {
  const auto [id1, id2] = Database::PairIdToImagePair(pair_id);
  return "pair " + std::to_string(id1) + "-" + std::to_string(id2) + " (pair_id " +
         std::to_string(pair_id) + ")";
}

FeatureMatches MatchesFromBlob(const std::string& path, const char* table, image_pair_t pair_id,
                               int64_t rows, int64_t cols, const std::string& blob) {
  if (rows > 0 && cols != 2) {
    THROW_ERROR("Database " << path << ": " << table << " row of " << PairRowName(pair_id) << " has "
                            << cols << " columns, expected 2");
  }
  CheckBlobSize(path, table, PairRowName(pair_id), rows, rows > 0 ? cols : 0, sizeof(point2D_t),
                blob.size());
  FeatureMatches matches(rows);
  static_assert(sizeof(FeatureMatch) == 2 * sizeof(point2D_t), "FeatureMatch must be packed");
  if (rows > 0) std::memcpy(matches.data(), blob.data(), blob.size());
  return matches;
}

template <typename Matrix>
Matrix MatrixFromBlob(const std::string& path, image_pair_t pair_id, const char* column,
                      const std::string& blob) {
  Matrix m = Matrix::Zero();
  if (blob.empty()) return m;  // NULL: a failed pair, or not estimated
  if (blob.size() != sizeof(double) * m.size()) {
    THROW_ERROR("Database " << path << ": two_view_geometries." << column << " of "
                            << PairRowName(pair_id) << " has " << blob.size() << " bytes, expected "
                            << sizeof(double) * m.size());
  }
  // Row-major on disk.
  Eigen::Matrix<double, Matrix::RowsAtCompileTime, Matrix::ColsAtCompileTime,
                Matrix::ColsAtCompileTime == 1 ? Eigen::ColMajor : Eigen::RowMajor>
      row_major;
  std::memcpy(row_major.data(), blob.data(), blob.size());
  m = row_major;
  return m;
}

template <typename Matrix>
void BindRowMajor(Statement* stmt, int idx, const Matrix& m, bool null) {
  if (null) return stmt->BindNull(idx);
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> row_major = m;
  stmt->BindBlob(idx, row_major.data(), sizeof(double) * m.size(), /*copy=*/true);
}

// The keypoints row count of an image, if it has a keypoints row.
using KeypointRowsOf = std::function<std::optional<int64_t>(image_t)>;

KeypointRowsOf QueryKeypointRows(sqlite3* db, Database::Impl* impl, const std::string& path) {
  return [=](image_t image_id) -> std::optional<int64_t> {
    Statement kp(db, impl, path, "SELECT rows FROM keypoints WHERE image_id = ?;");
    kp.BindInt64(1, image_id);
    if (!kp.Step()) return std::nullopt;
    return kp.ColumnInt64(0);
  };
}

// For the bulk readers: every image's count in one query (one statement per
// pair cost ~1 s of reading a 45k-pair database).
KeypointRowsOf AllKeypointRows(sqlite3* db, Database::Impl* impl, const std::string& path) {
  std::unordered_map<image_t, int64_t> rows;
  Statement kp(db, impl, path, "SELECT image_id, rows FROM keypoints;");
  while (kp.Step()) rows[static_cast<image_t>(kp.ColumnInt64(0))] = kp.ColumnInt64(1);
  return [rows = std::move(rows)](image_t image_id) -> std::optional<int64_t> {
    const auto it = rows.find(image_id);
    if (it == rows.end()) return std::nullopt;
    return it->second;
  };
}

// Match indices must address existing keypoints (when those are stored), so
// that no consumer indexes past a keypoint list.
void CheckMatchIndices(const std::string& path, const char* table, image_pair_t pair_id,
                       const FeatureMatches& matches, const KeypointRowsOf& keypoint_rows) {
  if (matches.empty()) return;
  const auto [id1, id2] = Database::PairIdToImagePair(pair_id);
  point2D_t max1 = 0, max2 = 0;
  for (const FeatureMatch& m : matches) {
    max1 = std::max(max1, m.point2D_idx1);
    max2 = std::max(max2, m.point2D_idx2);
  }
  for (const auto& [image_id, max_idx] : {std::make_pair(id1, max1), std::make_pair(id2, max2)}) {
    const std::optional<int64_t> rows = keypoint_rows(image_id);
    if (rows && static_cast<int64_t>(max_idx) >= *rows) {
      THROW_ERROR("Database " << path << ": " << table << " row of " << PairRowName(pair_id)
                              << " refers to keypoint " << max_idx << " of image " << image_id
                              << ", which has only " << *rows << " keypoints");
    }
  }
}

TwoViewGeometry GeometryFromRow(const Statement& stmt, const std::string& path, image_pair_t pair_id) {
  // Columns: rows, cols, data, config, F, E, H, qvec, tvec.
  TwoViewGeometry g;
  const int64_t config = stmt.ColumnInt64(3);
  if (config < 0 || config > static_cast<int>(TwoViewGeometryConfig::kMultiple)) {
    THROW_ERROR("Database " << path << ": two_view_geometries row of " << PairRowName(pair_id)
                            << " has unknown config " << config);
  }
  g.config = static_cast<TwoViewGeometryConfig>(config);
  g.inlier_matches = MatchesFromBlob(path, "two_view_geometries", pair_id, stmt.ColumnInt64(0),
                                     stmt.ColumnInt64(1), stmt.ColumnBlob(2, "two_view_geometries.data"));
  g.F = MatrixFromBlob<Eigen::Matrix3d>(path, pair_id, "F", stmt.ColumnBlob(4, "F"));
  g.E = MatrixFromBlob<Eigen::Matrix3d>(path, pair_id, "E", stmt.ColumnBlob(5, "E"));
  g.H = MatrixFromBlob<Eigen::Matrix3d>(path, pair_id, "H", stmt.ColumnBlob(6, "H"));
  g.qvec = MatrixFromBlob<Eigen::Vector4d>(path, pair_id, "qvec", stmt.ColumnBlob(7, "qvec"));
  g.tvec = MatrixFromBlob<Eigen::Vector3d>(path, pair_id, "tvec", stmt.ColumnBlob(8, "tvec"));
  return g;
}

void CheckPair(const std::string& path, image_t image_id1, image_t image_id2) {
  if (image_id1 == image_id2) {
    THROW_ERROR("Database " << path << ": image pair " << image_id1 << "-" << image_id2
                            << " pairs an image with itself");
  }
}

}  // namespace

FeatureKeypoints Database::ReadKeypoints(image_t image_id) const {
  SALIENTGS_DB_LOCK();
  Statement stmt(db_, impl_.get(), path_, "SELECT rows, cols, data FROM keypoints WHERE image_id = ?;");
  stmt.BindInt64(1, image_id);
  if (!stmt.Step()) {
    THROW_ERROR("Database " << path_ << " has no keypoints for image " << image_id
                            << " (run feature extraction first)");
  }
  const int64_t rows = stmt.ColumnInt64(0), cols = stmt.ColumnInt64(1);
  const std::string blob = stmt.ColumnBlob(2, "keypoints.data");
  if (rows > 0 && cols != 2 && cols != 4 && cols != 6) {
    THROW_ERROR("Database " << path_ << ": keypoints of image " << image_id << " have " << cols
                            << " columns, expected 2, 4 or 6");
  }
  CheckBlobSize(path_, "keypoints", ImageRowName(image_id), rows, rows > 0 ? cols : 0, sizeof(float),
                blob.size());
  FeatureKeypoints keypoints(rows);
  const float* data = reinterpret_cast<const float*>(blob.data());
  for (int64_t i = 0; i < rows; ++i) {
    const float* r = data + i * cols;
    FeatureKeypoint& kp = keypoints[i];
    float v[6];
    std::memcpy(v, r, sizeof(float) * cols);
    kp.x = v[0];
    kp.y = v[1];
    if (cols == 4) {
      // x, y, scale, orientation -> affine shape, as COLMAP's FeatureKeypoint(x, y, s, o).
      const float scale = v[2], orientation = v[3];
      if (!(scale >= 0)) {
        THROW_ERROR("Database " << path_ << ": keypoint " << i << " of image " << image_id
                                << " has a negative scale " << scale);
      }
      kp.a11 = scale * std::cos(orientation);
      kp.a12 = -scale * std::sin(orientation);
      kp.a21 = scale * std::sin(orientation);
      kp.a22 = scale * std::cos(orientation);
    } else if (cols == 6) {
      kp.a11 = v[2];
      kp.a12 = v[3];
      kp.a21 = v[4];
      kp.a22 = v[5];
    }
  }
  return keypoints;
}

FeatureDescriptors Database::ReadDescriptors(image_t image_id) const {
  SALIENTGS_DB_LOCK();
  Statement stmt(db_, impl_.get(), path_, "SELECT rows, cols, data FROM descriptors WHERE image_id = ?;");
  stmt.BindInt64(1, image_id);
  if (!stmt.Step()) {
    THROW_ERROR("Database " << path_ << " has no descriptors for image " << image_id
                            << " (run feature extraction first)");
  }
  const int64_t rows = stmt.ColumnInt64(0), cols = stmt.ColumnInt64(1);
  const std::string blob = stmt.ColumnBlob(2, "descriptors.data");
  if (rows > 0 && cols <= 0) {
    THROW_ERROR("Database " << path_ << ": descriptors of image " << image_id << " have " << cols
                            << " columns");
  }
  CheckBlobSize(path_, "descriptors", ImageRowName(image_id), rows, cols, 1, blob.size());
  // Descriptors are only meaningful row by row with their keypoints.
  Statement kp(db_, impl_.get(), path_, "SELECT rows FROM keypoints WHERE image_id = ?;");
  kp.BindInt64(1, image_id);
  if (kp.Step() && kp.ColumnInt64(0) != rows) {
    THROW_ERROR("Database " << path_ << ": image " << image_id << " has " << rows
                            << " descriptors but " << kp.ColumnInt64(0) << " keypoints");
  }
  FeatureDescriptors descriptors(rows, cols);
  if (!blob.empty()) std::memcpy(descriptors.data(), blob.data(), blob.size());
  return descriptors;
}

FeatureMatches Database::ReadMatches(image_t image_id1, image_t image_id2) const {
  SALIENTGS_DB_LOCK();
  const image_pair_t pair_id = ImagePairToPairId(image_id1, image_id2);
  Statement stmt(db_, impl_.get(), path_, "SELECT rows, cols, data FROM matches WHERE pair_id = ?;");
  stmt.BindInt64(1, static_cast<int64_t>(pair_id));
  if (!stmt.Step()) {
    THROW_ERROR("Database " << path_ << " has no matches for image pair " << image_id1 << "-" << image_id2);
  }
  FeatureMatches matches = MatchesFromBlob(path_, "matches", pair_id, stmt.ColumnInt64(0),
                                           stmt.ColumnInt64(1), stmt.ColumnBlob(2, "matches.data"));
  CheckMatchIndices(path_, "matches", pair_id, matches, QueryKeypointRows(db_, impl_.get(), path_));
  if (SwapImagePair(image_id1, image_id2)) {
    for (FeatureMatch& m : matches) std::swap(m.point2D_idx1, m.point2D_idx2);
  }
  return matches;
}

std::vector<std::pair<image_pair_t, FeatureMatches>> Database::ReadAllMatches() const {
  SALIENTGS_DB_LOCK();
  const KeypointRowsOf keypoint_rows = AllKeypointRows(db_, impl_.get(), path_);
  Statement stmt(db_, impl_.get(), path_, "SELECT pair_id, rows, cols, data FROM matches;");
  std::vector<std::pair<image_pair_t, FeatureMatches>> all;
  while (stmt.Step()) {
    const image_pair_t pair_id = static_cast<image_pair_t>(stmt.ColumnInt64(0));
    all.emplace_back(pair_id, MatchesFromBlob(path_, "matches", pair_id, stmt.ColumnInt64(1),
                                              stmt.ColumnInt64(2), stmt.ColumnBlob(3, "matches.data")));
    CheckMatchIndices(path_, "matches", pair_id, all.back().second, keypoint_rows);
  }
  return all;
}

TwoViewGeometry Database::ReadTwoViewGeometry(image_t image_id1, image_t image_id2) const {
  SALIENTGS_DB_LOCK();
  const image_pair_t pair_id = ImagePairToPairId(image_id1, image_id2);
  Statement stmt(db_, impl_.get(), path_,
                 "SELECT rows, cols, data, config, F, E, H, qvec, tvec FROM two_view_geometries "
                 "WHERE pair_id = ?;");
  stmt.BindInt64(1, static_cast<int64_t>(pair_id));
  if (!stmt.Step()) {
    THROW_ERROR("Database " << path_ << " has no two-view geometry for image pair " << image_id1
                            << "-" << image_id2);
  }
  TwoViewGeometry g = GeometryFromRow(stmt, path_, pair_id);
  CheckMatchIndices(path_, "two_view_geometries", pair_id, g.inlier_matches, QueryKeypointRows(db_, impl_.get(), path_));
  return SwapImagePair(image_id1, image_id2) ? g.Inverse() : g;
}

std::vector<std::pair<image_pair_t, TwoViewGeometry>> Database::ReadTwoViewGeometries() const {
  SALIENTGS_DB_LOCK();
  const KeypointRowsOf keypoint_rows = AllKeypointRows(db_, impl_.get(), path_);
  Statement stmt(db_, impl_.get(), path_,
                 "SELECT rows, cols, data, config, F, E, H, qvec, tvec, pair_id FROM two_view_geometries;");
  std::vector<std::pair<image_pair_t, TwoViewGeometry>> all;
  while (stmt.Step()) {
    const image_pair_t pair_id = static_cast<image_pair_t>(stmt.ColumnInt64(9));
    all.emplace_back(pair_id, GeometryFromRow(stmt, path_, pair_id));
    CheckMatchIndices(path_, "two_view_geometries", pair_id, all.back().second.inlier_matches, keypoint_rows);
  }
  return all;
}

std::vector<std::pair<image_pair_t, int>> Database::ReadTwoViewGeometryNumInliers() const {
  SALIENTGS_DB_LOCK();
  Statement stmt(db_, impl_.get(), path_, "SELECT pair_id, rows FROM two_view_geometries;");
  std::vector<std::pair<image_pair_t, int>> all;
  while (stmt.Step()) {
    const int64_t rows = stmt.ColumnInt64(1);
    if (rows < 0 || rows > std::numeric_limits<int>::max()) {
      THROW_ERROR("Database " << path_ << ": two_view_geometries row has a bad row count " << rows);
    }
    all.emplace_back(static_cast<image_pair_t>(stmt.ColumnInt64(0)), static_cast<int>(rows));
  }
  return all;
}

void Database::WriteKeypoints(image_t image_id, const FeatureKeypoints& keypoints) {
  SALIENTGS_DB_LOCK();
  std::vector<float> data;
  data.reserve(keypoints.size() * 6);
  for (const FeatureKeypoint& kp : keypoints) {
    data.insert(data.end(), {kp.x, kp.y, kp.a11, kp.a12, kp.a21, kp.a22});
  }
  Statement stmt(db_, impl_.get(), path_, "INSERT INTO keypoints(image_id, rows, cols, data) VALUES(?, ?, ?, ?);");
  stmt.BindInt64(1, image_id);
  stmt.BindInt64(2, static_cast<int64_t>(keypoints.size()));
  stmt.BindInt64(3, 6);
  stmt.BindBlob(4, data.data(), data.size() * sizeof(float));
  stmt.Run();
}

void Database::WriteDescriptors(image_t image_id, const FeatureDescriptors& descriptors) {
  SALIENTGS_DB_LOCK();
  Statement kp(db_, impl_.get(), path_, "SELECT rows FROM keypoints WHERE image_id = ?;");
  kp.BindInt64(1, image_id);
  if (kp.Step() && kp.ColumnInt64(0) != descriptors.rows()) {
    THROW_ERROR("Cannot write " << descriptors.rows() << " descriptors for image " << image_id
                                << " to database " << path_ << ": it has " << kp.ColumnInt64(0)
                                << " keypoints");
  }
  Statement stmt(db_, impl_.get(), path_, "INSERT INTO descriptors(image_id, rows, cols, data) VALUES(?, ?, ?, ?);");
  stmt.BindInt64(1, image_id);
  stmt.BindInt64(2, descriptors.rows());
  stmt.BindInt64(3, descriptors.cols());
  stmt.BindBlob(4, descriptors.data(), static_cast<size_t>(descriptors.size()));
  stmt.Run();
}

void Database::WriteMatches(image_t image_id1, image_t image_id2, const FeatureMatches& matches) {
  SALIENTGS_DB_LOCK();
  CheckPair(path_, image_id1, image_id2);
  const image_pair_t pair_id = ImagePairToPairId(image_id1, image_id2);
  FeatureMatches stored = matches;
  if (SwapImagePair(image_id1, image_id2)) {
    for (FeatureMatch& m : stored) std::swap(m.point2D_idx1, m.point2D_idx2);
  }
  Statement stmt(db_, impl_.get(), path_, "INSERT INTO matches(pair_id, rows, cols, data) VALUES(?, ?, ?, ?);");
  stmt.BindInt64(1, static_cast<int64_t>(pair_id));
  stmt.BindInt64(2, static_cast<int64_t>(stored.size()));
  stmt.BindInt64(3, 2);
  stmt.BindBlob(4, stored.data(), stored.size() * sizeof(FeatureMatch));
  stmt.Run();
}

void Database::WriteTwoViewGeometry(image_t image_id1, image_t image_id2, const TwoViewGeometry& geometry) {
  SALIENTGS_DB_LOCK();
  CheckPair(path_, image_id1, image_id2);
  const image_pair_t pair_id = ImagePairToPairId(image_id1, image_id2);
  const TwoViewGeometry g = SwapImagePair(image_id1, image_id2) ? geometry.Inverse() : geometry;
  Statement stmt(db_, impl_.get(), path_,
                 "INSERT INTO two_view_geometries(pair_id, rows, cols, data, config, F, E, H, qvec, "
                 "tvec) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?);");
  stmt.BindInt64(1, static_cast<int64_t>(pair_id));
  stmt.BindInt64(2, static_cast<int64_t>(g.inlier_matches.size()));
  stmt.BindInt64(3, 2);
  stmt.BindBlob(4, g.inlier_matches.data(), g.inlier_matches.size() * sizeof(FeatureMatch));
  stmt.BindInt64(5, static_cast<int>(g.config));
  // As COLMAP 3.8: a pair without inliers stores NULL matrices.
  const bool null = g.inlier_matches.empty();
  BindRowMajor(&stmt, 6, g.F, null);
  BindRowMajor(&stmt, 7, g.E, null);
  BindRowMajor(&stmt, 8, g.H, null);
  BindRowMajor(&stmt, 9, g.qvec, null);
  BindRowMajor(&stmt, 10, g.tvec, null);
  stmt.Run();
}

void Database::DeleteMatches(image_t image_id1, image_t image_id2) {
  SALIENTGS_DB_LOCK();
  Statement stmt(db_, impl_.get(), path_, "DELETE FROM matches WHERE pair_id = ?;");
  stmt.BindInt64(1, static_cast<int64_t>(ImagePairToPairId(image_id1, image_id2)));
  stmt.Run();
}

void Database::DeleteTwoViewGeometry(image_t image_id1, image_t image_id2) {
  SALIENTGS_DB_LOCK();
  Statement stmt(db_, impl_.get(), path_, "DELETE FROM two_view_geometries WHERE pair_id = ?;");
  stmt.BindInt64(1, static_cast<int64_t>(ImagePairToPairId(image_id1, image_id2)));
  stmt.Run();
}

void Database::ClearMatches() {
  SALIENTGS_DB_LOCK();
  Statement(db_, impl_.get(), path_, "DELETE FROM matches;").Run();
}

void Database::ClearTwoViewGeometries() {
  SALIENTGS_DB_LOCK();
  Statement(db_, impl_.get(), path_, "DELETE FROM two_view_geometries;").Run();
}

}  // namespace salientgs
