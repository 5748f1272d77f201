// The input photos of `colmap salientgs`: which files of --image_path are
// photos, so a workspace inside (or equal to) the image folder never feeds our
// own outputs back as images, and which of them COLMAP could not read.
#pragma once

#include <string>
#include <vector>

namespace salientgs {

// What salientgs writes inside its workspace (folders; temporary siblings are hidden).
extern const std::vector<std::string> kWorkspaceOutputFolders;

// Image files (by extension: the formats COLMAP's reader takes) under
// image_path, recursively, as sorted relative paths with '/'. Skipped: hidden
// entries and, when the workspace lies inside image_path, its output folders
// and hidden entries.
std::vector<std::string> ListInputPhotos(const std::string& image_path, const std::string& workspace_path);

// Whether the workspace lies inside (or is) the image folder.
bool WorkspaceInsideImages(const std::string& image_path, const std::string& workspace_path);

// Names, sizes and modification times of the photos, as one hash.
std::string PhotoListFingerprint(const std::string& image_path, const std::vector<std::string>& photos);

// True when every readable photo has the size of the first one.
bool PhotosShareOneSize(const std::string& image_path, const std::vector<std::string>& photos);

// The photos that the database has no image for (COLMAP skipped them: unreadable or empty files).
std::vector<std::string> PhotosMissingFromDatabase(const std::string& database_path,
                                                   const std::vector<std::string>& photos);

}  // namespace salientgs
