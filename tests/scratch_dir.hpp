#pragma once
// A fresh, empty directory under the system temp folder (outside the checkout), removed with
// everything in it when the object goes. The process id in its name keeps parallel test
// processes apart.
#include <unistd.h>

#include <filesystem>
#include <string>

namespace inspect3d::test {

struct ScratchDir {
  std::filesystem::path path;
  explicit ScratchDir(const std::string& name)
      : path(std::filesystem::temp_directory_path() /
             ("inspect3d_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~ScratchDir() { std::filesystem::remove_all(path); }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
};

}  // namespace inspect3d::test
