// gs/checkpoint: everything needed to continue training bit-for-bit on the
// same backend: parameters, Adam moments and step counters, the random
// generator and the image order. Binary, versioned, written atomically.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gs_trainer/render/backend.h"
#include "gs_trainer/strategy/gaussian_sampler.h"

namespace salientgs {

// Fixed-size records of the trainer's own (the training and held-out logs), kept as bytes: the
// checkpoint does not know their layout, only that a reader built with another layout
// (record_size) must not use them.
struct CheckpointRecords {
  uint32_t record_size = 0;
  std::vector<char> bytes;
};

struct TrainingCheckpoint {
  int iteration = 0;            // completed iterations
  int num_train_views = 0;      // guards against resuming on other data
  std::string scene_fingerprint;  // SceneFingerprint of the data it was written for (empty before v4)
  GaussianParams params;
  OptimizerState optimizer;
  std::string rng_state;        // std::mt19937_64 as written by operator<<
  std::vector<int> image_order; // the current epoch's permutation
  int order_position = 0;       // next entry of image_order
  std::vector<double> pose_state;  // PoseRefiner::State() (empty without pose refinement)
  std::vector<double> intrinsics_state;  // IntrinsicsRefiner::State() (empty without intrinsics refinement)
  std::vector<double> held_out_pose_state;  // the held-out views' PoseRefiner::State() (fit during training)
  TrackPointState track_points;         // the BA term's track points and their Adam state
  SamplerState sampler_state;           // GaussianSampler::State() (the importance scores)
  // Version 5: what the run's outputs report besides the model, so a resumed run's logs and
  // timings are the whole run's.
  double train_seconds = 0;
  int64_t iterations_trained = 0;
  CheckpointRecords training_log, eval_log;
};

void WriteCheckpoint(const std::string& path, const TrainingCheckpoint& checkpoint);
// Throws salientgs::Error naming the file when it is missing, truncated or not a checkpoint.
TrainingCheckpoint ReadCheckpoint(const std::string& path);
// The same from memory (what the fuzzer drives); `source` names it in errors.
TrainingCheckpoint ParseCheckpoint(const std::string& bytes, const std::string& source);

}  // namespace salientgs
