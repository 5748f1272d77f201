// Stage 5: feature tracks from the verified matches (first_order_sfm.md section 6).
// Beyond the reference: a wrong match that would put two keypoints of one image
// into one track is refused ("split", the default) instead of dropping the
// whole merged track ("drop", the reference's parity mode). Matches are joined
// best first (smallest epipolar error of the decomposed relative pose), so the
// wrong ones tend to be the refused ones.
#pragma once

#include <vector>

#include "colmap_ext/global_sfm/view_graph.h"
#include "colmap_ext/util/enum_names.h"

namespace salientgs {

enum class TrackConflictPolicy { kSplit, kDrop };
inline const auto& EnumNames(TrackConflictPolicy) {
  static constexpr EnumName<TrackConflictPolicy> kNames[] = {{TrackConflictPolicy::kSplit, "split"},
                                                             {TrackConflictPolicy::kDrop, "drop"}};
  return kNames;
}

struct TrackOptions {
  TrackConflictPolicy conflict_policy = TrackConflictPolicy::kSplit;
  int min_track_size = 2;

  bool Check() const;
};

struct TrackObservation {
  int image_idx = 0;
  int keypoint_idx = 0;
};

struct Tracks {
  // CSR: the observations of track t are observations[offsets[t] .. offsets[t+1]),
  // sorted by image index.
  std::vector<size_t> offsets{0};
  std::vector<TrackObservation> observations;
  size_t NumTracks() const { return offsets.size() - 1; }
  size_t NumObservations() const { return observations.size(); }
};

struct TrackSummary {
  size_t num_tracks = 0;
  size_t num_observations = 0;
  size_t num_refused_matches = 0;   // split mode: joins that would conflict
  size_t num_dropped_tracks = 0;    // drop mode: conflicting tracks
  size_t num_inactive_matches = 0;  // matches not inside one kept track
};

// Uses the pairs between registered images; sets pair.match_active.
Tracks BuildTracks(const TrackOptions& options, ViewGraph* graph, TrackSummary* summary);

}  // namespace salientgs
