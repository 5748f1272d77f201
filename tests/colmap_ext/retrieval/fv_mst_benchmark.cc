// Benchmark driver for scripts/benchmark/fv_mst_*.sh (not a test): runs the
// retrieval pipeline (GMM + FV + k-NN + MST) on
//   synthetic: --num_images N images of --descriptors D synthetic SIFT rows, or
//   database:  the SIFT of a COLMAP database (--database_path),
// and prints one JSON line with the time per step and the retrieval precision
// (share of k-NN pairs inside one group: synthetic place, or the first folder
// of the image name for a multi-scene collection).
// With --run_matcher 1 it instead runs the whole fv_mst_matcher body on the
// database (RunFvMstMatching: retrieval, pair list, COLMAP matches_importer),
// forwarding --SiftMatching.*, for builds without the front-end binary.
#include <sys/resource.h>

#include <iostream>
#include <map>

#include "colmap_ext/exe/fv_mst_matching_option_registration.h"
#include "colmap_ext/controllers/option_manager.h"
#include "colmap_ext/io/database.h"
#include "colmap_ext/retrieval/collection_reader.h"
#include "colmap_ext/retrieval/fv_mst_matching.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/timer.h"
#include "tests/colmap_ext/retrieval/synthetic_places.h"

using namespace salientgs;

// CPU seconds of this process (all threads): less sensitive than wall time to
// other jobs on a shared machine.
static double CpuSeconds() {
  rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

int main(int argc, char** argv) {
  FLAGS_logtostderr = true;
  google::InitGoogleLogging(argv[0]);
  std::string database_path;
  int num_images = 1000, descriptors = 1000, images_per_place = 10;
  bool run_matcher = false;
  FvMstMatchingOptions options;
  OptionManager om("fv_mst_benchmark");
  om.AddDefaultOption("database_path", &database_path, "COLMAP database (empty = synthetic)");
  om.AddDefaultOption("num_images", &num_images, "synthetic images");
  om.AddDefaultOption("descriptors", &descriptors, "synthetic descriptors per image");
  om.AddDefaultOption("images_per_place", &images_per_place, "synthetic images per place");
  om.AddDefaultOption("run_matcher", &run_matcher, "run the full matcher on --database_path");
  RegisterFvMstMatchingOptions(&om, &options);
  om.AddPassThroughSection("SiftMatching", "forwarded to COLMAP with --run_matcher 1");
  if (!om.Parse(argc, argv)) return om.HelpRequested() ? 0 : 1;
  try {
    if (run_matcher) {
      const FvMstMatchingSummary s = RunFvMstMatching(database_path, options, om.PassThroughArgs("SiftMatching"));
      std::cout << FormatFvMstSummary(s) << "{\"retrieval_s\": " << s.retrieval.Total()
                << ", \"matching_s\": " << s.matching_s << ", \"read_s\": " << s.read_s
                << ", \"pairs\": " << s.num_pairs << ", \"verified\": " << s.num_verified_pairs << "}" << std::endl;
      return 0;
    }
    std::vector<FeatureDescriptors> sets;
    std::vector<std::string> names;
    std::vector<std::string> groups;
    Timer timer;
    if (database_path.empty()) {
      auto places = testing::MakeSyntheticPlaces(std::max(1, num_images / images_per_place), images_per_place,
                                                 descriptors, 7, 30, 200);
      sets = std::move(places.descriptors);
      names = places.names;
      for (int p : places.place) groups.push_back(std::to_string(p));
    } else {
      Database db(database_path, false);
      ImageCollection c = ReadImageCollection(db, options);
      sets = std::move(c.descriptors);
      names = c.names;
      for (const auto& n : names) groups.push_back(n.substr(0, n.find('/')));
    }
    const double input_s = timer.ElapsedSeconds();
    const double cpu_before = CpuSeconds();
    const RetrievalResult r = RetrieveImagePairs(sets, names, options);
    const double retrieval_cpu_s = CpuSeconds() - cpu_before;
    int knn = 0, same = 0, cross_total = 0;
    for (const auto& p : r.pairs) {
      cross_total += groups[p.image1] != groups[p.image2];
      if (!(p.sources & kPairFromKnn)) continue;
      ++knn;
      same += groups[p.image1] == groups[p.image2];
    }
    const auto& t = r.timings;
    std::cout << "{\"num_images\": " << names.size() << ", \"pca_dims\": " << r.descriptor_dims
              << ", \"num_components\": " << options.num_components << ", \"k\": " << options.num_neighbors
              << ", \"exact\": " << (r.stats.exact_search ? "true" : "false")
              << ", \"input_s\": " << input_s << ", \"sampling_s\": " << t.sampling_s << ", \"pca_s\": " << t.pca_s
              << ", \"gmm_s\": " << t.gmm_s << ", \"encoding_s\": " << t.encoding_s << ", \"knn_s\": " << t.knn_s
              << ", \"graph_s\": " << t.graph_s << ", \"retrieval_s\": " << t.Total() << ", \"retrieval_cpu_s\": " << retrieval_cpu_s
              << ", \"pairs\": " << r.pairs.size() << ", \"knn_pairs\": " << knn
              << ", \"knn_same_group\": " << same << ", \"cross_group_pairs\": " << cross_total
              << ", \"components_before\": " << r.stats.components_before
              << ", \"components_after\": " << r.stats.components_after << "}" << std::endl;
  } catch (const Error& e) {
    std::cerr << "ERROR: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
