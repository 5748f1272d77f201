// Reads a collection's SIFT descriptors from a COLMAP 3.8 database for
// retrieval: images in name order (ids follow extraction threads, names do
// not), each sampled to at most descriptors_per_image rows while reading so
// memory stays at N x descriptors_per_image x 128 bytes.
#pragma once

#include <string>
#include <vector>

#include "colmap_ext/io/database.h"
#include "colmap_ext/retrieval/fv_mst_options.h"

namespace salientgs {

struct ImageCollection {
  std::vector<image_t> image_ids;                // per image, name order
  std::vector<std::string> names;
  std::vector<FeatureDescriptors> descriptors;   // sampled; empty = no features
  size_t NumImages() const { return names.size(); }
};

// Throws salientgs::Error when the database has no images or no image has
// descriptors (with a hint to run feature_extractor).
ImageCollection ReadImageCollection(const Database& database, const FvMstMatchingOptions& options);

}  // namespace salientgs
