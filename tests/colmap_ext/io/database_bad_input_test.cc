// The database layer on broken or foreign input: clear errors naming the
// file and the problem, and the file left untouched.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include "colmap_ext/io/database.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "tests/colmap_ext/io/io_test_utils.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

using testing::ReadBytes;
using testing::TempDir;
using testing::WriteBytes;

void ExecSql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err), SQLITE_OK) << (err ? err : "");
  sqlite3_free(err);
  sqlite3_close(db);
}

std::string OpenError(const std::string& path, bool create = true) {
  try {
    Database db(path, create);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// A database with one camera and two images (ids 1, 2).
std::string MakeSmallDatabase(const TempDir& tmp) {
  const std::string path = tmp.File("db.db");
  Database db(path);
  db.WriteCamera(Camera::Create(0, CameraModelId::kSimpleRadial, 100, 64, 48));
  Image img;
  img.camera_id = 1;
  img.name = "a.jpg";
  db.WriteImage(img);
  img.name = "b.jpg";
  db.WriteImage(img);
  return path;
}

#define EXPECT_ERROR_CONTAINS(expr, text)                                          \
  do {                                                                             \
    try {                                                                          \
      expr;                                                                        \
      ADD_FAILURE() << #expr << " did not throw";                                  \
    } catch (const Error& e) {                                                     \
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what(); \
    }                                                                              \
  } while (0)

TEST(DatabaseBadInput, NotSqliteIsRejectedAndUntouched) {
  TempDir tmp;
  const std::string path = tmp.File("images.txt");
  WriteBytes(path, "# not a database\n1 2 3\n");
  const std::string error = OpenError(path);
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("not an SQLite database"), std::string::npos) << error;
  EXPECT_EQ(ReadBytes(path), "# not a database\n1 2 3\n");
  // SQLite magic followed by garbage.
  std::string garbage = std::string("SQLite format 3\0", 16) + std::string(4000, '\x5a');
  WriteBytes(path, garbage);
  EXPECT_NE(OpenError(path), "");
  EXPECT_EQ(ReadBytes(path), garbage);
  EXPECT_NE(OpenError(tmp.path()).find("folder"), std::string::npos);
  EXPECT_NE(OpenError(tmp.File("missing.db"), /*create=*/false).find("does not exist"), std::string::npos);
  EXPECT_NE(OpenError(tmp.File("no/such/dir/x.db")), "");
}

// What only reads a database never writes to it: a 0-byte file or an SQLite file without
// COLMAP's tables is an error, and stays as it was (no schema added).
TEST(DatabaseBadInput, ReadOnlyOpensNeverWrite) {
  TempDir tmp;
  const std::string empty = tmp.File("empty.db");
  WriteBytes(empty, "");
  try {
    Database db(empty, /*create=*/false, DatabaseAccess::kReadOnly);
    ADD_FAILURE() << "opened an empty file as a database";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("none of COLMAP's tables"), std::string::npos) << e.what();
  }
  EXPECT_EQ(ReadBytes(empty), "");
  const std::string other = tmp.File("other.db");
  ExecSql(other, "CREATE TABLE people(name TEXT);");
  const std::string before = ReadBytes(other);
  EXPECT_THROW(Database(other, false, DatabaseAccess::kReadOnly), Error);
  EXPECT_EQ(ReadBytes(other), before);
  EXPECT_THROW(Database(tmp.File("absent.db"), true, DatabaseAccess::kReadOnly), Error);
  EXPECT_FALSE(ExistsFile(tmp.File("absent.db")));
  // A real database reads fine read-only, and refuses writes.
  const std::string good = tmp.File("good.db");
  {
    Database db(good);
    Camera camera;
    camera.model_id = CameraModelId::kSimplePinhole;
    camera.width = camera.height = 10;
    camera.params = {10, 5, 5};
    db.WriteCamera(camera);
  }
  const std::string good_before = ReadBytes(good);
  {
    Database db(good, false, DatabaseAccess::kReadOnly);
    EXPECT_EQ(db.ReadAllCameras().size(), 1u);
  }
  EXPECT_EQ(ReadBytes(good), good_before);
}

TEST(DatabaseBadInput, WrongSchemaIsRejected) {
  TempDir tmp;
  const std::string other = tmp.File("other.db");
  ExecSql(other, "CREATE TABLE people(name TEXT);");
  EXPECT_NE(OpenError(other).find("table 'cameras' is missing"), std::string::npos);
  // No COLMAP table was added to the foreign database.
  EXPECT_NE(OpenError(other).find("is missing"), std::string::npos);

  const std::string missing_column = tmp.File("col.db");
  { Database db(missing_column); }
  ExecSql(missing_column, "ALTER TABLE cameras RENAME TO old; CREATE TABLE cameras(camera_id INTEGER, "
                          "model INTEGER, width INTEGER, height INTEGER, params BLOB);");
  EXPECT_NE(OpenError(missing_column).find("'prior_focal_length'"), std::string::npos);

  // A COLMAP 4.x style database (rigs/frames, images without priors).
  const std::string v4 = tmp.File("v4.db");
  { Database db(v4); }
  ExecSql(v4, "CREATE TABLE rigs(rig_id INTEGER); CREATE TABLE frames(frame_id INTEGER); "
              "DROP TABLE images; CREATE TABLE images(image_id INTEGER, name TEXT, camera_id INTEGER);");
  EXPECT_NE(OpenError(v4).find("COLMAP 4.x"), std::string::npos) << OpenError(v4);
}

TEST(DatabaseBadInput, OldGeometryTableIsUpgradedAsColmapDoes) {
  TempDir tmp;
  const std::string path = tmp.File("old.db");
  { Database db(path); }
  ExecSql(path, "DROP TABLE two_view_geometries; CREATE TABLE two_view_geometries(pair_id INTEGER "
                "PRIMARY KEY NOT NULL, rows INTEGER NOT NULL, cols INTEGER NOT NULL, data BLOB, config "
                "INTEGER NOT NULL); PRAGMA user_version = 0;");
  Database db(path);
  EXPECT_NO_THROW(db.ReadTwoViewGeometries());
}

TEST(DatabaseBadInput, BlobAndModelErrors) {
  TempDir tmp;
  const std::string path = MakeSmallDatabase(tmp);
  ExecSql(path, "INSERT INTO keypoints VALUES(1, 5, 6, zeroblob(100));");
  ExecSql(path, "INSERT INTO keypoints VALUES(2, 3, 5, zeroblob(60));");
  ExecSql(path, "INSERT INTO descriptors VALUES(2, 4, 128, zeroblob(512));");
  ExecSql(path, "INSERT INTO cameras VALUES(2, 12, 10, 10, zeroblob(32), 0);");
  ExecSql(path, "INSERT INTO cameras VALUES(3, 2, 10, 10, zeroblob(24), 0);");
  ExecSql(path, "INSERT INTO matches VALUES(2147483649, 2, 2, zeroblob(15));");
  ExecSql(path, "INSERT INTO two_view_geometries VALUES(2147483649, 0, 2, NULL, 9, NULL, NULL, NULL, NULL, NULL);");
  Database db(path);
  EXPECT_ERROR_CONTAINS(db.ReadKeypoints(1), "needs 120");
  EXPECT_ERROR_CONTAINS(db.ReadKeypoints(2), "5 columns");
  EXPECT_ERROR_CONTAINS(db.ReadDescriptors(2), "4 descriptors but 3 keypoints");
  EXPECT_ERROR_CONTAINS(db.ReadCamera(2), "unknown camera model id 12");
  EXPECT_ERROR_CONTAINS(db.ReadAllCameras(), "unknown camera model id 12");
  EXPECT_ERROR_CONTAINS(db.ReadCamera(3), "expected 4 doubles");
  EXPECT_ERROR_CONTAINS(db.ReadMatches(1, 2), "15 bytes");
  EXPECT_ERROR_CONTAINS(db.ReadTwoViewGeometry(2, 1), "unknown config 9");
  EXPECT_ERROR_CONTAINS(db.ReadCamera(99), "no camera with id 99");
  EXPECT_ERROR_CONTAINS(db.ReadImage(99), "no image with id 99");
  // Every message names the database file.
  EXPECT_ERROR_CONTAINS(db.ReadKeypoints(1), path);
}

TEST(DatabaseBadInput, RowMismatchAndOutOfRangeMatchesOnWrite) {
  TempDir tmp;
  Database db(MakeSmallDatabase(tmp));
  db.WriteKeypoints(1, FeatureKeypoints(5));
  db.WriteKeypoints(2, FeatureKeypoints(2));
  EXPECT_ERROR_CONTAINS(db.WriteDescriptors(1, FeatureDescriptors(4, 128)), "it has 5 keypoints");
  EXPECT_ERROR_CONTAINS(db.WriteKeypoints(1, FeatureKeypoints(5)), "UNIQUE");  // no silent overwrite
  db.WriteMatches(2, 1, {{1, 4}, {1, 7}});  // image 1 has 5 keypoints
  EXPECT_ERROR_CONTAINS(db.ReadMatches(1, 2), "keypoint 7 of image 1");
  EXPECT_ERROR_CONTAINS(db.ReadAllMatches(), "keypoint 7 of image 1");  // the bulk reader's one-query counts
  EXPECT_ERROR_CONTAINS(db.WriteMatches(1, 1, {}), "itself");
  Camera bad = Camera::Create(0, CameraModelId::kPinhole, 1, 2, 2);
  bad.model_id = static_cast<CameraModelId>(12);
  EXPECT_ERROR_CONTAINS(db.WriteCamera(bad), "unknown camera model id 12");
  Image orphan;
  orphan.name = "c.jpg";
  orphan.camera_id = 77;  // foreign key
  EXPECT_ERROR_CONTAINS(db.WriteImage(orphan), "FOREIGN KEY");
  EXPECT_EQ(db.NumImages(), 2u);
}

TEST(DatabaseBadInput, DatabaseWithoutFeatures) {
  TempDir tmp;
  Database db(MakeSmallDatabase(tmp));
  EXPECT_EQ(db.NumKeypoints(), 0u);
  EXPECT_EQ(db.NumDescriptors(), 0u);
  EXPECT_FALSE(db.ExistsKeypoints(1));
  EXPECT_ERROR_CONTAINS(db.ReadKeypoints(1), "no keypoints for image 1");
  EXPECT_ERROR_CONTAINS(db.ReadDescriptors(2), "no descriptors for image 2");
  EXPECT_ERROR_CONTAINS(db.ReadMatches(1, 2), "no matches");
  EXPECT_TRUE(db.ReadAllMatches().empty());
  EXPECT_TRUE(db.ReadTwoViewGeometries().empty());
}

}  // namespace
}  // namespace salientgs
