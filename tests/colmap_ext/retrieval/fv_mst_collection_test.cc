// Real photos: fountain-P11 + Herz-Jesus-P8 + entry-P10 + sceaux-castle as one
// unordered 40-image collection (names keep their scene folder). COLMAP CPU
// SIFT (downscaled to keep CI at a few minutes), our retrieval, COLMAP's
// matching of the selected pairs and COLMAP's mapper.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "colmap_ext/controllers/colmap_runner.h"
#include "colmap_ext/io/database.h"
#include "colmap_ext/io/model_io.h"
#include "colmap_ext/retrieval/collection_reader.h"
#include "colmap_ext/retrieval/fv_mst_matching.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

const std::vector<std::string> kScenes = {"fountain-P11", "Herz-Jesus-P8", "entry-P10", "sceaux-castle"};

std::string SceneOf(const std::string& name) { return name.substr(0, name.find('/')); }

class FvMstCollection : public ::testing::Test {
 protected:
  // Extracts once for all tests of the suite.
  static void SetUpTestSuite() {
    if (testing::SharedDataDir().empty() || testing::RealColmapExecutable().empty()) return;
    dir_ = new testing::TempDir();
    const std::string data = testing::SharedDataDir();
    std::ofstream list(dir_->File("images.txt"));
    for (const auto& scene : kScenes) {
      for (const auto& f : ListFileNames(JoinPaths(data, scene + "/images"))) {
        list << scene << "/images/" << f << "\n";
        ++num_images_[scene];
      }
    }
    list.close();
    RunColmapCommand("feature_extractor",
                     {"--database_path", dir_->File("features.db"), "--image_path", data,
                      "--image_list_path", dir_->File("images.txt"), "--ImageReader.single_camera_per_folder",
                      "1", "--SiftExtraction.max_image_size", "800", "--SiftExtraction.max_num_features",
                      "2500"});
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static testing::TempDir* dir_;
  static std::map<std::string, int> num_images_;
};
testing::TempDir* FvMstCollection::dir_ = nullptr;
std::map<std::string, int> FvMstCollection::num_images_;

TEST_F(FvMstCollection, SmallKSelectsSameScenePairs) {
  SKIP_WITHOUT_SHARED_DATA();
  SKIP_WITHOUT_COLMAP();
  FvMstMatchingOptions options;
  options.num_neighbors = 5;
  Database db(dir_->File("features.db"), false);
  const ImageCollection c = ReadImageCollection(db, options);
  ASSERT_EQ(c.NumImages(), 40u);
  const RetrievalResult r = RetrieveImagePairs(c.descriptors, c.names, options);
  EXPECT_EQ(r.stats.components_after, 1);
  int knn_pairs = 0, same_scene = 0, beyond_knn = 0;
  for (const auto& p : r.pairs) {
    if (!(p.sources & kPairFromKnn)) {
      ++beyond_knn;
      continue;
    }
    ++knn_pairs;
    same_scene += SceneOf(c.names[p.image1]) == SceneOf(c.names[p.image2]);
  }
  LOG(INFO) << same_scene << " of " << knn_pairs << " k-NN pairs are same-scene; " << beyond_knn
            << " spanning-tree-only or extra-edge pairs";
  EXPECT_GE(same_scene, 0.95 * knn_pairs) << same_scene << " of " << knn_pairs;
  // Four unrelated scenes: the spanning tree needs at least three cross-scene edges.
  int cross = 0;
  for (const auto& p : r.pairs) cross += SceneOf(c.names[p.image1]) != SceneOf(c.names[p.image2]);
  EXPECT_GE(cross, 3);
}

TEST_F(FvMstCollection, K20LetsTheMapperRegisterEveryImage) {
  SKIP_WITHOUT_SHARED_DATA();
  SKIP_WITHOUT_COLMAP();
  const std::string db_path = dir_->File("k20.db");
  std::filesystem::copy_file(dir_->File("features.db"), db_path);
  FvMstMatchingOptions options;
  options.num_neighbors = 20;
  const FvMstMatchingSummary s = RunFvMstMatching(db_path, options, {});
  LOG(INFO) << FormatFvMstSummary(s);
  EXPECT_EQ(s.num_images, 40);
  EXPECT_LT(s.num_pairs, s.num_all_pairs);
  EXPECT_GT(s.num_verified_pairs, 100);

  CreateDirIfNotExists(dir_->File("sparse"));
  // min_model_size 5: Herz-Jesus-P8 has 8 images, fewer than COLMAP's default
  // minimum model size (10), which would discard its model whatever the pairs.
  RunColmapCommand("mapper", {"--database_path", db_path, "--image_path", testing::SharedDataDir(),
                              "--output_path", dir_->File("sparse"), "--Mapper.min_model_size", "5"});
  // Per scene, the most images registered in one model.
  std::map<std::string, int> registered;
  for (int m = 0; ExistsDir(dir_->File("sparse/" + std::to_string(m))); ++m) {
    const Reconstruction model = ReadModel(dir_->File("sparse/" + std::to_string(m)));
    std::map<std::string, int> counts;
    for (const auto& [id, image] : model.Images()) ++counts[SceneOf(image.name)];
    for (const auto& [scene, n] : counts) registered[scene] = std::max(registered[scene], n);
  }
  for (const auto& scene : kScenes) {
    EXPECT_EQ(registered[scene], num_images_[scene]) << scene;
  }
}

}  // namespace
}  // namespace salientgs
