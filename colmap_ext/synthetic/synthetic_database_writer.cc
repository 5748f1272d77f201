// Writing a SyntheticDatabase as a COLMAP 3.8 database plus its ground truth.
#include <filesystem>

#include "colmap_ext/io/database.h"
#include "colmap_ext/io/model_io.h"
#include "colmap_ext/synthetic/synthetic_database.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/progress.h"
#include "colmap_ext/util/timer.h"
#include "colmap_ext/util/string.h"

namespace salientgs {

void WriteSyntheticDatabase(const SyntheticDatabase& scene, const std::string& database_path) {
  THROW_CHECK_EQ(scene.images.size(), scene.keypoints.size());
  THROW_CHECK_MSG(scene.descriptors.empty() || scene.descriptors.size() == scene.images.size(),
                  "descriptors must be given for every image or none");
  Timer timer;
  const std::string parent = ParentPath(database_path);
  if (!parent.empty()) CreateDirIfNotExists(parent);
  WriteFileAtomically(database_path, [&](const std::string& tmp_path) {
    Database database(tmp_path, /*create=*/true);
    {
      // One transaction: SQLite is ~100x faster than with one commit per row.
      DatabaseTransaction transaction(&database);
      for (const Camera& camera : scene.cameras) database.WriteCamera(camera, /*use_id=*/true);
      for (size_t i = 0; i < scene.images.size(); ++i) {
        const image_t id = database.WriteImage(scene.images[i], /*use_id=*/true);
        database.WriteKeypoints(id, scene.keypoints[i]);
        if (!scene.descriptors.empty()) database.WriteDescriptors(id, scene.descriptors[i]);
      }
      ProgressBar progress("writing verified pairs", static_cast<int64_t>(scene.pairs.size()), "pairs");
      for (size_t p = 0; p < scene.pairs.size(); ++p) {
        const SyntheticVerifiedPair& pair = scene.pairs[p];
        if (scene.write_raw_matches) {
          database.WriteMatches(pair.image_id1, pair.image_id2, pair.geometry.inlier_matches);
        }
        database.WriteTwoViewGeometry(pair.image_id1, pair.image_id2, pair.geometry);
        if (p % 1000 == 0) progress.Update(static_cast<int64_t>(p));
      }
      progress.Finish();
      transaction.Commit();
    }
    database.Close();
  });
  LOG(INFO) << "Wrote synthetic database " << database_path << " (" << scene.images.size() << " images, "
            << scene.pairs.size() << " verified pairs) in " << FormatDuration(timer.ElapsedSeconds());
}

SyntheticDatabase SynthesizeDatabaseFiles(const SyntheticDatabaseOptions& options,
                                          const std::string& database_path,
                                          const std::string& gt_model_dir) {
  SyntheticDatabase scene = SynthesizeDatabase(options);
  WriteSyntheticDatabase(scene, database_path);
  if (!gt_model_dir.empty()) {
    const std::string parent = ParentPath(gt_model_dir);
    if (!parent.empty()) CreateDirIfNotExists(parent);
    WriteModelAtomically(gt_model_dir, scene.ground_truth, ModelFormat::kBinary);
    LOG(INFO) << "Wrote the ground-truth model to " << gt_model_dir;
  }
  return scene;
}

}  // namespace salientgs
