#include "colmap_ext/global_sfm/tracks.h"

#include <gtest/gtest.h>

namespace salientgs {
namespace {

// Three images, keypoint k of every image is 3D point k; pair (0, 2) has one
// wrong match that links point 0 of image 0 with point 1 of image 2.
ViewGraph MakeTrackGraph() {
  ViewGraph graph;
  graph.groups.resize(1);
  for (int i = 0; i < 3; ++i) {
    SfmImage image;
    image.image_id = i + 1;
    image.registered = true;
    image.keypoints.assign(4, Eigen::Vector2d::Zero());
    graph.images.push_back(image);
  }
  const auto add_pair = [&](int a, int b, std::vector<Eigen::Vector2i> matches, std::vector<float> errors) {
    ImagePair pair;
    pair.image_idx1 = a;
    pair.image_idx2 = b;
    pair.valid_rotation = true;
    pair.matches = std::move(matches);
    pair.match_errors = std::move(errors);
    graph.pairs.push_back(pair);
  };
  add_pair(0, 1, {{0, 0}, {1, 1}, {2, 2}, {3, 3}}, {1e-4f, 1e-4f, 1e-4f, 1e-4f});
  add_pair(1, 2, {{0, 0}, {1, 1}, {2, 2}}, {1e-4f, 1e-4f, 1e-4f});
  add_pair(0, 2, {{0, 1}, {2, 2}}, {5e-3f, 1e-4f});  // (0, 1) is wrong
  return graph;
}

TEST(Tracks, SplitRefusesTheConflictingMatch) {
  ViewGraph graph = MakeTrackGraph();
  TrackSummary summary;
  const Tracks tracks = BuildTracks(TrackOptions(), &graph, &summary);
  EXPECT_EQ(tracks.NumTracks(), 4u);  // points 0, 1, 2 (3 views) and 3 (2 views)
  EXPECT_EQ(tracks.NumObservations(), 11u);
  EXPECT_EQ(summary.num_refused_matches, 1u);
  EXPECT_FALSE(graph.pairs[2].match_active[0]);
  EXPECT_TRUE(graph.pairs[2].match_active[1]);
  for (size_t t = 0; t < tracks.NumTracks(); ++t) {
    for (size_t o = tracks.offsets[t] + 1; o < tracks.offsets[t + 1]; ++o) {
      EXPECT_LT(tracks.observations[o - 1].image_idx, tracks.observations[o].image_idx);
    }
  }
}

TEST(Tracks, DropPolicyDiscardsTheMergedTrack) {
  ViewGraph graph = MakeTrackGraph();
  TrackOptions options;
  options.conflict_policy = TrackConflictPolicy::kDrop;
  TrackSummary summary;
  const Tracks tracks = BuildTracks(options, &graph, &summary);
  EXPECT_EQ(tracks.NumTracks(), 2u);  // points 0 and 1 merged and dropped
  EXPECT_EQ(summary.num_dropped_tracks, 1u);
}

TEST(Tracks, InvalidPolicyIsRejected) {
  TrackOptions options;
  options.conflict_policy = static_cast<TrackConflictPolicy>(7);  // no name: only a cast makes one
  EXPECT_FALSE(options.Check());
}

}  // namespace
}  // namespace salientgs
