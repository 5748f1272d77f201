// COLMAP 3.8 sparse model files (cameras, images, points3D) in .bin and .txt.
// Readers throw salientgs::Error naming the file and the problem (missing,
// truncated, unknown camera model, bad count, ...). Writers write each file
// to a temporary path and rename it into place.
#pragma once

#include <string>

#include "colmap_ext/io/reconstruction.h"

namespace salientgs {

enum class ModelFormat { kBinary, kText };

// Reads `dir`: the .bin files when all three exist, else the .txt files (as COLMAP).
Reconstruction ReadModel(const std::string& dir);
Reconstruction ReadModelBinary(const std::string& dir);
Reconstruction ReadModelText(const std::string& dir);

// Writes the three files of `format` into `dir` (created if needed).
void WriteModel(const std::string& dir, const Reconstruction& reconstruction,
                ModelFormat format = ModelFormat::kBinary);
// Writes the model into a fresh temporary folder and renames it to `dir`:
// a failure leaves any previous `dir` untouched.
void WriteModelAtomically(const std::string& dir, const Reconstruction& reconstruction,
                          ModelFormat format = ModelFormat::kBinary);

// The single files (used by the above; exposed for tests and fuzzers).
void ReadCamerasBinary(const std::string& path, Reconstruction* reconstruction);
void ReadImagesBinary(const std::string& path, Reconstruction* reconstruction);
void ReadPoints3DBinary(const std::string& path, Reconstruction* reconstruction);
void ReadCamerasText(const std::string& path, Reconstruction* reconstruction);
void ReadImagesText(const std::string& path, Reconstruction* reconstruction);
void ReadPoints3DText(const std::string& path, Reconstruction* reconstruction);
void WriteCamerasBinary(const std::string& path, const Reconstruction& reconstruction);
void WriteImagesBinary(const std::string& path, const Reconstruction& reconstruction);
void WritePoints3DBinary(const std::string& path, const Reconstruction& reconstruction);
void WriteCamerasText(const std::string& path, const Reconstruction& reconstruction);
void WriteImagesText(const std::string& path, const Reconstruction& reconstruction);
void WritePoints3DText(const std::string& path, const Reconstruction& reconstruction);

// Parse from memory (what the fuzzers drive); `source` names the input in errors.
void ParseCamerasBinary(const std::string& bytes, const std::string& source, Reconstruction* reconstruction);
void ParseImagesBinary(const std::string& bytes, const std::string& source, Reconstruction* reconstruction);
void ParsePoints3DBinary(const std::string& bytes, const std::string& source, Reconstruction* reconstruction);
void ParseCamerasText(const std::string& text, const std::string& source, Reconstruction* reconstruction);
void ParseImagesText(const std::string& text, const std::string& source, Reconstruction* reconstruction);
void ParsePoints3DText(const std::string& text, const std::string& source, Reconstruction* reconstruction);

}  // namespace salientgs
