#include "colmap_ext/io/database.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <thread>

#include "colmap_ext/util/logging.h"
#include "tests/colmap_ext/io/io_test_utils.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

using testing::TempDir;

FeatureKeypoints MakeKeypoints(int n, float offset) {
  FeatureKeypoints kps(n);
  for (int i = 0; i < n; ++i) {
    kps[i].x = offset + i + 0.5f;
    kps[i].y = 2 * i + 0.25f;
    kps[i].a11 = 1.5f + i;
    kps[i].a12 = -0.5f;
    kps[i].a21 = 0.25f;
    kps[i].a22 = 2.0f;
  }
  return kps;
}

TEST(Database, PairIdEncoding) {
  EXPECT_EQ(Database::ImagePairToPairId(1, 2), 2147483647ull + 2);
  EXPECT_EQ(Database::ImagePairToPairId(2, 1), 2147483647ull + 2);
  EXPECT_EQ(Database::ImagePairToPairId(5, 3), 3 * 2147483647ull + 5);
  for (const auto& [a, b] : std::vector<std::pair<image_t, image_t>>{
           {1, 2}, {7, 3}, {0, 9}, {2147483646u, 1}, {100000, 99999}}) {
    const auto [i1, i2] = Database::PairIdToImagePair(Database::ImagePairToPairId(a, b));
    EXPECT_EQ(i1, std::min(a, b));
    EXPECT_EQ(i2, std::max(a, b));
  }
  EXPECT_TRUE(Database::SwapImagePair(3, 2));
  EXPECT_FALSE(Database::SwapImagePair(2, 3));
  EXPECT_THROW(Database::ImagePairToPairId(2147483647u, 1), Error);
}

TEST(Database, CreatesColmapSchema) {
  TempDir tmp;
  { Database db(tmp.File("a.db")); }
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(tmp.File("a.db").c_str(), &raw), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(raw, "PRAGMA user_version;", -1, &stmt, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(stmt, 0), 3800);
  sqlite3_finalize(stmt);
  ASSERT_EQ(sqlite3_prepare_v2(raw, "SELECT COUNT(*) FROM sqlite_master WHERE name IN ('cameras', 'images', "
                               "'keypoints', 'descriptors', 'matches', 'two_view_geometries', 'index_name');",
                               -1, &stmt, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(stmt, 0), 7);
  sqlite3_finalize(stmt);
  sqlite3_close(raw);
}

TEST(Database, RoundTripAllTables) {
  TempDir tmp;
  Database db(tmp.File("db.db"));
  Camera cam = Camera::Create(0, CameraModelId::kOpenCV, 800, 640, 480);
  cam.params[4] = -0.1;
  cam.has_prior_focal_length = true;
  const camera_t cam_id = db.WriteCamera(cam);
  EXPECT_EQ(cam_id, 1u);
  Camera cam2 = Camera::Create(42, CameraModelId::kThinPrismFisheye, 300, 100, 50);
  EXPECT_EQ(db.WriteCamera(cam2, /*use_id=*/true), 42u);
  const Camera back = db.ReadCamera(cam_id);
  EXPECT_EQ(back.model_id, CameraModelId::kOpenCV);
  EXPECT_EQ(back.params, cam.params);
  EXPECT_EQ(back.width, 640u);
  EXPECT_TRUE(back.has_prior_focal_length);
  EXPECT_EQ(db.ReadAllCameras().size(), 2u);

  Image img;
  img.name = "a/b.jpg";
  img.camera_id = cam_id;
  img.prior_tvec = Eigen::Vector3d(48.1, 2.3, 100);
  const image_t id1 = db.WriteImage(img);
  img.name = "c.jpg";
  img.image_id = 9;
  img.prior_tvec.setConstant(std::nan(""));
  const image_t id9 = db.WriteImage(img, true);
  EXPECT_EQ(id9, 9u);
  EXPECT_EQ(db.NumImages(), 2u);
  const Image rb = db.ReadImageWithName("a/b.jpg");
  EXPECT_EQ(rb.image_id, id1);
  EXPECT_EQ(rb.prior_tvec, Eigen::Vector3d(48.1, 2.3, 100));
  EXPECT_TRUE(rb.prior_qvec.array().isNaN().all());
  EXPECT_TRUE(db.ReadImage(9).prior_tvec.array().isNaN().all());
  EXPECT_TRUE(db.ExistsImageWithName("c.jpg"));
  EXPECT_THROW(db.WriteImage(img), Error);  // duplicate name

  const FeatureKeypoints kps1 = MakeKeypoints(5, 0), kps9 = MakeKeypoints(7, 100);
  db.WriteKeypoints(id1, kps1);
  db.WriteKeypoints(id9, kps9);
  const FeatureKeypoints kb = db.ReadKeypoints(id9);
  ASSERT_EQ(kb.size(), 7u);
  EXPECT_EQ(kb[3].x, kps9[3].x);
  EXPECT_EQ(kb[3].a11, kps9[3].a11);
  EXPECT_EQ(kb[3].a22, kps9[3].a22);
  EXPECT_EQ(db.NumKeypoints(), 12u);

  FeatureDescriptors desc(5, 128);
  for (int i = 0; i < desc.size(); ++i) desc.data()[i] = static_cast<uint8_t>(i * 7);
  db.WriteDescriptors(id1, desc);
  EXPECT_EQ(db.ReadDescriptors(id1), desc);
  EXPECT_EQ(db.NumDescriptors(), 5u);

  // Written larger-id-first: stored swapped, read back in either order.
  const FeatureMatches matches = {{6, 0}, {2, 3}, {0, 4}};  // idx1 in image 9, idx2 in image 1
  db.WriteMatches(id9, id1, matches);
  const FeatureMatches m91 = db.ReadMatches(id9, id1);
  const FeatureMatches m19 = db.ReadMatches(id1, id9);
  ASSERT_EQ(m91.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(m91[k].point2D_idx1, matches[k].point2D_idx1);
    EXPECT_EQ(m91[k].point2D_idx2, matches[k].point2D_idx2);
    EXPECT_EQ(m19[k].point2D_idx1, matches[k].point2D_idx2);
    EXPECT_EQ(m19[k].point2D_idx2, matches[k].point2D_idx1);
  }
  const auto all = db.ReadAllMatches();
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].first, Database::ImagePairToPairId(id1, id9));
  EXPECT_EQ(all[0].second[0].point2D_idx1, 0u);  // stored smaller-id-first
  EXPECT_EQ(all[0].second[0].point2D_idx2, 6u);
  EXPECT_TRUE(db.ExistsMatches(id1, id9));
  EXPECT_EQ(db.NumMatchedPairs(), 1u);

  TwoViewGeometry g;
  g.config = TwoViewGeometryConfig::kCalibrated;
  g.inlier_matches = {{6, 0}, {0, 4}};
  g.F << 1, 2, 3, 4, 5, 6, 7, 8, 10;
  g.E << 0, -1, 2, 1, 0, -3, -2, 3, 0;
  g.H << 2, 0.1, 3, 0, 1.5, -1, 0.01, 0, 1;
  g.qvec = Eigen::Vector4d(std::cos(0.2), std::sin(0.2), 0, 0);
  g.tvec = Eigen::Vector3d(1, 2, 3);
  db.WriteTwoViewGeometry(id9, id1, g);
  const TwoViewGeometry g91 = db.ReadTwoViewGeometry(id9, id1);
  EXPECT_EQ(g91.config, g.config);
  EXPECT_TRUE(g91.F.isApprox(g.F));
  EXPECT_TRUE(g91.E.isApprox(g.E));
  EXPECT_TRUE(g91.H.isApprox(g.H, 1e-12));
  EXPECT_TRUE(g91.qvec.isApprox(g.qvec));
  EXPECT_TRUE(g91.tvec.isApprox(g.tvec));
  const TwoViewGeometry g19 = db.ReadTwoViewGeometry(id1, id9);
  EXPECT_EQ(g19.F, g.F.transpose());
  EXPECT_TRUE(g19.H.isApprox(g.H.inverse()));
  EXPECT_EQ(g19.inlier_matches[0].point2D_idx1, 0u);
  EXPECT_EQ(g19.inlier_matches[0].point2D_idx2, 6u);
  EXPECT_EQ(db.NumVerifiedPairs(), 1u);
  ASSERT_EQ(db.ReadTwoViewGeometryNumInliers().size(), 1u);
  EXPECT_EQ(db.ReadTwoViewGeometryNumInliers()[0].second, 2);
  EXPECT_EQ(db.ReadTwoViewGeometries().size(), 1u);

  // Updates.
  cam.camera_id = cam_id;
  cam.params[0] = 900;
  db.UpdateCamera(cam);
  EXPECT_EQ(db.ReadCamera(cam_id).params[0], 900);
  Image upd = db.ReadImage(id9);
  upd.name = "d.jpg";
  db.UpdateImage(upd);
  EXPECT_EQ(db.ReadImage(id9).name, "d.jpg");
  cam.camera_id = 77;
  EXPECT_THROW(db.UpdateCamera(cam), Error);

  // Deletes.
  db.DeleteMatches(id1, id9);
  EXPECT_FALSE(db.ExistsMatches(id9, id1));
  db.DeleteTwoViewGeometry(id9, id1);
  EXPECT_FALSE(db.ExistsTwoViewGeometry(id1, id9));
}

TEST(Database, FailedPairHasNullBlobsAndReadsAsEmpty) {
  TempDir tmp;
  Database db(tmp.File("db.db"));
  const camera_t c = db.WriteCamera(Camera::Create(0, CameraModelId::kSimplePinhole, 1, 2, 2));
  Image img;
  img.camera_id = c;
  img.name = "1";
  db.WriteImage(img);
  img.name = "2";
  db.WriteImage(img);
  db.WriteMatches(1, 2, {});
  db.WriteTwoViewGeometry(2, 1, TwoViewGeometry());
  EXPECT_EQ(db.NumVerifiedPairs(), 0u);
  EXPECT_TRUE(db.ReadMatches(1, 2).empty());
  const TwoViewGeometry g = db.ReadTwoViewGeometry(2, 1);
  EXPECT_EQ(g.config, TwoViewGeometryConfig::kUndefined);
  EXPECT_TRUE(g.H.isZero());  // not NaN
  db.Close();
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(tmp.File("db.db").c_str(), &raw), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(raw, "SELECT rows, cols, typeof(data), typeof(F), typeof(qvec) FROM "
                               "two_view_geometries;", -1, &stmt, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(stmt, 0), 0);
  EXPECT_EQ(sqlite3_column_int(stmt, 1), 2);
  for (int col = 2; col < 5; ++col) {
    EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(stmt, col)), "null");
  }
  sqlite3_finalize(stmt);
  sqlite3_close(raw);
}

TEST(Database, KeypointColumnLayouts) {
  TempDir tmp;
  const std::string path = tmp.File("db.db");
  {
    Database db(path);
    db.WriteCamera(Camera::Create(0, CameraModelId::kSimplePinhole, 1, 2, 2));
    Image img;
    img.camera_id = 1;
    for (const char* name : {"a", "b"}) {
      img.name = name;
      db.WriteImage(img);
    }
  }
  // 2 columns: x, y; 4 columns: x, y, scale, orientation (as COLMAP reads them).
  const float two[] = {1.5f, 2.5f, 3.5f, 4.5f};
  const float four[] = {10, 20, 2, static_cast<float>(M_PI / 2)};
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(raw, "INSERT INTO keypoints VALUES(?, ?, ?, ?);", -1, &stmt, nullptr), SQLITE_OK);
  for (const auto& [id, rows, cols, data] :
       {std::make_tuple(1, 2, 2, static_cast<const void*>(two)), std::make_tuple(2, 1, 4, static_cast<const void*>(four))}) {
    sqlite3_bind_int(stmt, 1, id);
    sqlite3_bind_int(stmt, 2, rows);
    sqlite3_bind_int(stmt, 3, cols);
    sqlite3_bind_blob(stmt, 4, data, rows * cols * 4, SQLITE_STATIC);
    ASSERT_EQ(sqlite3_step(stmt), SQLITE_DONE);
    sqlite3_reset(stmt);
  }
  sqlite3_finalize(stmt);
  sqlite3_close(raw);
  Database db(path);
  const FeatureKeypoints a = db.ReadKeypoints(1);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[1].x, 3.5f);
  EXPECT_EQ(a[1].a11, 1.0f);
  EXPECT_EQ(a[1].a12, 0.0f);
  const FeatureKeypoints b = db.ReadKeypoints(2);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_NEAR(b[0].a11, 0, 1e-6);
  EXPECT_NEAR(b[0].a12, -2, 1e-6);
  EXPECT_NEAR(b[0].a21, 2, 1e-6);
  EXPECT_NEAR(b[0].ComputeScale(), 2, 1e-6);
  EXPECT_NEAR(b[0].ComputeOrientation(), M_PI / 2, 1e-6);
}

TEST(Database, TransactionsCommitAndRollBack) {
  TempDir tmp;
  Database db(tmp.File("db.db"));
  {
    DatabaseTransaction t(&db);
    db.WriteCamera(Camera::Create(0, CameraModelId::kSimplePinhole, 1, 2, 2));
  }  // rolled back
  EXPECT_EQ(db.NumCameras(), 0u);
  {
    DatabaseTransaction t(&db);
    db.WriteCamera(Camera::Create(0, CameraModelId::kSimplePinhole, 1, 2, 2));
    t.Commit();
    EXPECT_THROW(t.Commit(), Error);
  }
  EXPECT_EQ(db.NumCameras(), 1u);
  db.Close();
  EXPECT_EQ(Database(tmp.File("db.db")).NumCameras(), 1u);
}

TEST(Database, ConcurrentReadersShareOneConnection) {
  TempDir tmp;
  Database db(tmp.File("db.db"));
  db.WriteCamera(Camera::Create(0, CameraModelId::kSimplePinhole, 1, 2, 2));
  for (int i = 0; i < 8; ++i) {
    Image img;
    img.camera_id = 1;
    img.name = std::to_string(i);
    const image_t id = db.WriteImage(img);
    db.WriteKeypoints(id, MakeKeypoints(50 + i, static_cast<float>(i)));
  }
  std::vector<std::thread> threads;
  std::vector<int> ok(4, 0);
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 50; ++rep) {
        for (image_t id = 1; id <= 8; ++id) ok[t] += db.ReadKeypoints(id).size() == 49 + id;
      }
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t) EXPECT_EQ(ok[t], 400);
}

}  // namespace
}  // namespace salientgs
