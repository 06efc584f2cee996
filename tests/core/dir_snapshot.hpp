#pragma once
// A directory tree as data, to assert that something was left untouched byte for byte.
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

namespace inspect3d::test {

using DirSnapshot = std::map<std::string, std::string>;

namespace detail {
inline void snapshot_into(const std::filesystem::path& root, const std::filesystem::path& dir,
                          DirSnapshot& s) {
  namespace fs = std::filesystem;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string rel = e.path().lexically_relative(root).string();
    const fs::file_status st = e.symlink_status();
    if (fs::is_symlink(st)) {
      s[rel] = "link:" + fs::read_symlink(e.path()).string();
    } else if (fs::is_directory(st)) {
      s[rel] = "dir";
      snapshot_into(root, e.path(), s);
    } else {
      std::ifstream in(e.path(), std::ios::binary);
      std::ostringstream bytes;
      bytes << in.rdbuf();
      s[rel] = "file:" + bytes.str();
    }
  }
}
}  // namespace detail

/// Every entry under `root`: relative path -> "dir", "link:<target>" or "file:<bytes>". Links
/// are not followed (tests make loops).
inline DirSnapshot snapshot(const std::filesystem::path& root) {
  DirSnapshot s;
  detail::snapshot_into(root, root, s);
  return s;
}

}  // namespace inspect3d::test
