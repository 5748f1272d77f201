// Filesystem helpers. Outputs are written to a temporary sibling and renamed
// into place, so a failure never leaves a half-written file or folder behind.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace salientgs {

bool ExistsFile(const std::string& path);
bool ExistsDir(const std::string& path);
// Throws salientgs::Error naming `what` and the path when it is not a readable file.
void RequireFile(const std::string& path, const std::string& what);
void RequireDir(const std::string& path, const std::string& what);
void CreateDirIfNotExists(const std::string& path);  // with parents
std::string JoinPaths(const std::string& a, const std::string& b);
std::string ParentPath(const std::string& path);
std::string FileName(const std::string& path);
// Sorted (by name) regular files directly in `dir`, as names relative to it.
std::vector<std::string> ListFileNames(const std::string& dir);
std::string ReadTextFile(const std::string& path);

// A unique temporary path next to `path` (same directory, so rename is atomic).
std::string TemporarySiblingPath(const std::string& path);

// Calls write(tmp_path), then renames tmp_path to `path`. On exception the
// temporary file is removed and `path` is untouched.
void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& tmp_path)>& write);
// Same for a folder: write(tmp_dir) fills a fresh temporary folder which then
// replaces `dir` (an existing `dir` is removed only after the write succeeded).
void WriteDirAtomically(const std::string& dir,
                        const std::function<void(const std::string& tmp_dir)>& write);
// The second half of WriteDirAtomically: the finished folder `filled` (a sibling
// of `dir`) replaces `dir`; on failure the previous `dir` is restored.
void MoveDirIntoPlace(const std::string& filled, const std::string& dir);

}  // namespace salientgs
