// COLMAP 3.8 SQLite database: the exact schema, typed reads and writes, the
// pair_id encoding and the smaller-id-first storage rule.
//
// Reads and writes take (image_id1, image_id2) in any order: when id1 > id2
// the stored data (smaller id first) is swapped / inverted on the way in and
// out, exactly as COLMAP does. Errors throw salientgs::Error naming the
// database file and the problem (not a database, wrong schema, bad blob size,
// unknown camera model, missing row).
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "colmap_ext/io/camera.h"
#include "colmap_ext/io/features.h"
#include "colmap_ext/io/reconstruction.h"
#include "colmap_ext/io/types.h"

struct sqlite3;

namespace salientgs {

// kReadOnly: for commands that only read (the mapper, summaries); the file is
// never modified, not even to add the schema to an empty one.
enum class DatabaseAccess { kReadWrite, kReadOnly };

class Database {
 public:
  Database();
  // Opens (and, when absent and create = true, creates) the database.
  explicit Database(const std::string& path, bool create = true,
                    DatabaseAccess access = DatabaseAccess::kReadWrite);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  // Creates the 3.8 tables when missing (CREATE TABLE IF NOT EXISTS, as COLMAP
  // does); rejects files that are not SQLite or whose tables do not have the
  // 3.8 columns.
  void Open(const std::string& path, bool create = true, DatabaseAccess access = DatabaseAccess::kReadWrite);
  void Close();
  const std::string& Path() const { return path_; }
  bool IsOpen() const { return db_ != nullptr; }
  // True when the file could only be opened read-only (e.g. a read-only share).
  bool IsReadOnly() const { return read_only_; }

  // PRAGMA user_version that COLMAP 3.8 stamps on every database it opens.
  static constexpr int kSchemaVersion = 3800;

  static image_pair_t ImagePairToPairId(image_t image_id1, image_t image_id2);
  static std::pair<image_t, image_t> PairIdToImagePair(image_pair_t pair_id);
  // True when the stored orientation is the reverse of (image_id1, image_id2).
  static bool SwapImagePair(image_t image_id1, image_t image_id2) { return image_id1 > image_id2; }

  size_t NumCameras() const;
  size_t NumImages() const;
  size_t NumKeypoints() const;      // summed over images
  size_t NumDescriptors() const;    // summed over images
  size_t NumMatchedPairs() const;   // rows in matches
  size_t NumVerifiedPairs() const;  // rows in two_view_geometries with rows > 0

  bool ExistsCamera(camera_t camera_id) const;
  bool ExistsImage(image_t image_id) const;
  bool ExistsImageWithName(const std::string& name) const;
  bool ExistsKeypoints(image_t image_id) const;
  bool ExistsDescriptors(image_t image_id) const;
  bool ExistsMatches(image_t image_id1, image_t image_id2) const;
  bool ExistsTwoViewGeometry(image_t image_id1, image_t image_id2) const;

  Camera ReadCamera(camera_t camera_id) const;
  std::vector<Camera> ReadAllCameras() const;
  // Images carry name, camera_id and priors; poses and points2D are empty.
  Image ReadImage(image_t image_id) const;
  Image ReadImageWithName(const std::string& name) const;
  std::vector<Image> ReadAllImages() const;
  // 2-, 4- and 6-column blobs are all accepted.
  FeatureKeypoints ReadKeypoints(image_t image_id) const;
  FeatureDescriptors ReadDescriptors(image_t image_id) const;
  FeatureMatches ReadMatches(image_t image_id1, image_t image_id2) const;
  std::vector<std::pair<image_pair_t, FeatureMatches>> ReadAllMatches() const;
  TwoViewGeometry ReadTwoViewGeometry(image_t image_id1, image_t image_id2) const;
  // All rows, including failed pairs (config 0, no inliers).
  std::vector<std::pair<image_pair_t, TwoViewGeometry>> ReadTwoViewGeometries() const;
  // (pair_id, number of inliers) for every row, without reading the blobs.
  std::vector<std::pair<image_pair_t, int>> ReadTwoViewGeometryNumInliers() const;

  // Returns the new id. With use_id = true the struct's id is used as is.
  camera_t WriteCamera(const Camera& camera, bool use_id = false);
  image_t WriteImage(const Image& image, bool use_id = false);
  void UpdateCamera(const Camera& camera);
  void UpdateImage(const Image& image);
  // Keypoints are written in the 6-column layout.
  void WriteKeypoints(image_t image_id, const FeatureKeypoints& keypoints);
  void WriteDescriptors(image_t image_id, const FeatureDescriptors& descriptors);
  void WriteMatches(image_t image_id1, image_t image_id2, const FeatureMatches& matches);
  void WriteTwoViewGeometry(image_t image_id1, image_t image_id2, const TwoViewGeometry& geometry);

  void DeleteMatches(image_t image_id1, image_t image_id2);
  void DeleteTwoViewGeometry(image_t image_id1, image_t image_id2);
  void ClearMatches();
  void ClearTwoViewGeometries();

  // Explicit transactions for bulk writes (see DatabaseTransaction). Write*
  // calls insert new rows (like COLMAP, an existing row is an error: Delete*
  // it first); Update* change existing ones.
  void BeginTransaction();
  void CommitTransaction();
  void RollbackTransaction();

 public:
  // Implementation detail (database_internal.h): prepared statements cached
  // per SQL text, and the connection mutex that every public method locks, so
  // one Database may be shared between threads.
  struct Impl;

 private:
  void CreateOrCheckSchema(bool writable);
  sqlite3* db_ = nullptr;
  std::string path_;
  bool read_only_ = false;
  std::unique_ptr<Impl> impl_;
};

// Begins a transaction; Commit() ends it; destroyed without Commit() it rolls back.
class DatabaseTransaction {
 public:
  explicit DatabaseTransaction(Database* database);
  ~DatabaseTransaction();
  void Commit();

 private:
  Database* database_;
  bool done_ = false;
};

}  // namespace salientgs
