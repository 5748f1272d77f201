#include "colmap_ext/retrieval/collection_reader.h"

#include <algorithm>

#include "colmap_ext/retrieval/descriptor_sampling.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/progress.h"

namespace salientgs {

ImageCollection ReadImageCollection(const Database& database, const FvMstMatchingOptions& options) {
  std::vector<Image> images = database.ReadAllImages();
  if (images.empty()) {
    THROW_ERROR("Database " << database.Path() << " has no images. Run `colmap feature_extractor "
                            << "--database_path " << database.Path() << " --image_path ...` first.");
  }
  std::sort(images.begin(), images.end(), [](const Image& a, const Image& b) { return a.name < b.name; });
  ImageCollection collection;
  ProgressBar progress("Reading descriptors", static_cast<int64_t>(images.size()), "images");
  size_t with_features = 0;
  for (size_t i = 0; i < images.size(); ++i) {
    collection.image_ids.push_back(images[i].image_id);
    collection.names.push_back(images[i].name);
    FeatureDescriptors descriptors(0, 128);
    if (database.ExistsDescriptors(images[i].image_id)) {
      descriptors = SampleImageDescriptors(database.ReadDescriptors(images[i].image_id),
                                           options.descriptors_per_image, options.seed, i);
    }
    with_features += descriptors.rows() > 0;
    collection.descriptors.push_back(std::move(descriptors));
    progress.Update(static_cast<int64_t>(i + 1));
  }
  progress.Finish();
  if (with_features == 0) {
    THROW_ERROR("Database " << database.Path() << " has " << images.size()
                            << " images but no SIFT descriptors. Run `colmap feature_extractor` first.");
  }
  return collection;
}

}  // namespace salientgs
