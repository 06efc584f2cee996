// Atomic writers (include/inspect3d/core/atomic_file.hpp). Each one applies the output-path policy
// (output_path.cpp) before it writes anything, and again just before it replaces anything, so a
// path that changed while the output was being produced is still not destroyed.
#include "inspect3d/core/atomic_file.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <sstream>

#include "inspect3d/core/error.hpp"

namespace inspect3d {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const fs::path& path, const std::string& why) {
  throw input_error(path.string(), "", why);
}

// A unique name beside `target` (an absolute path with a real last component, as returned by
// check_output_path), so the final rename never crosses a file system.
fs::path temporary_sibling(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  fs::path p = target;
  p += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  return p;
}

// Runs the caller's writer; std::filesystem errors become InputError naming the output.
void run_writer(const fs::path& shown, const OutputWriter& write, const fs::path& tmp) {
  try {
    write(tmp);
  } catch (const fs::filesystem_error& e) {
    std::string why = "cannot write: " + e.code().message();
    if (!e.path1().empty()) why += " (" + e.path1().string() + ")";
    fail(shown, why);
  }
}

void rename_or_fail(const fs::path& shown, const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec) fail(shown, "cannot move " + from.string() + " to " + to.string() + ": " + ec.message());
}

bool is_nonempty_directory(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(fs::symlink_status(p, ec)) && !fs::is_empty(p, ec);
}

// Puts the finished `tmp` directory at `target`. rename(2) replaces a missing or empty directory
// in one step; a non-empty one (inspect3d's own, checked by the caller) is moved aside first,
// restored if the new one cannot take its place, and deleted only after it has.
void replace_directory(const fs::path& shown, const fs::path& tmp, const fs::path& target) {
  if (!is_nonempty_directory(target)) return rename_or_fail(shown, tmp, target);
  const fs::path old = temporary_sibling(target);
  rename_or_fail(shown, target, old);
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    std::error_code restore;
    fs::rename(old, target, restore);
    fail(shown, "cannot move the new directory into place: " + ec.message());
  }
  fs::remove_all(old, ec);  // best effort: the new output is in place
}

void write_marker(const fs::path& dir) {
  std::ofstream out(dir / kOutputMarker, std::ios::binary);
  out << "Written by inspect3d. inspect3d may replace this directory as a whole when it is named "
         "as an output again; remove this file to protect it.\n";
  out.close();
  if (!out) fail(dir, "cannot write the output marker " + std::string(kOutputMarker));
}

// A file put in place by write_files_atomically, and the hard link (or copy) that keeps the file
// it replaced; `backup` is empty when there was none.
struct Committed {
  fs::path target, backup;
};

fs::path keep_previous(const fs::path& shown, const fs::path& target) {
  std::error_code ec;
  if (fs::symlink_status(target, ec).type() == fs::file_type::not_found) return {};
  const fs::path backup = temporary_sibling(target);
  fs::create_hard_link(target, backup, ec);  // the target itself stays where it is
  if (ec) {
    ec.clear();
    fs::copy_file(target, backup, ec);
  }
  if (ec) fail(shown, "cannot keep the previous file for a rollback: " + ec.message());
  return backup;
}

void roll_back(const std::vector<Committed>& done) {
  for (auto it = done.rbegin(); it != done.rend(); ++it) {
    std::error_code ec;
    if (it->backup.empty())
      fs::remove(it->target, ec);
    else
      fs::rename(it->backup, it->target, ec);
  }
}

void remove_quietly(const std::vector<fs::path>& paths) {
  for (const fs::path& p : paths) {
    std::error_code ec;
    if (!p.empty()) fs::remove(p, ec);
  }
}

// The policy again, just before replacing: the path must still be acceptable, and still lead to
// the same place (the temporary beside it was made for that place).
fs::path recheck(const fs::path& path, OutputKind kind, const fs::path& target) {
  if (check_output_path(path, kind) != target)
    fail(path, "changed while the output was being written (it now leads elsewhere)");
  return target;
}

// Renames each temporary into place; on the first failure the files already in place go back.
void commit_all(const std::vector<OutputFile>& files, const std::vector<fs::path>& targets,
                const std::vector<fs::path>& tmps) {
  std::vector<Committed> done;
  try {
    for (size_t i = 0; i < files.size(); ++i) {
      const fs::path target = recheck(files[i].path, OutputKind::File, targets[i]);
      Committed c{target, keep_previous(files[i].path, target)};
      try {
        rename_or_fail(files[i].path, tmps[i], target);
      } catch (...) {
        remove_quietly({c.backup});
        throw;
      }
      done.push_back(c);
    }
  } catch (...) {
    roll_back(done);
    throw;
  }
  for (const Committed& c : done) remove_quietly({c.backup});
}

}  // namespace

void write_atomically(const fs::path& path, const OutputWriter& write) {
  const fs::path target = check_output_path(path, OutputKind::File);
  const fs::path tmp = temporary_sibling(target);
  try {
    run_writer(path, write, tmp);
    rename_or_fail(path, tmp, recheck(path, OutputKind::File, target));
  } catch (...) {
    remove_quietly({tmp});
    throw;
  }
}

void write_directory_atomically(const fs::path& dir, const OutputWriter& write) {
  const fs::path target = check_output_path(dir, OutputKind::Directory);
  const fs::path tmp = temporary_sibling(target);
  try {
    run_writer(
        dir,
        [&](const fs::path& t) {
          fs::create_directory(t);
          write(t);
        },
        tmp);
    write_marker(tmp);
    replace_directory(dir, tmp, recheck(dir, OutputKind::Directory, target));
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    throw;
  }
}

void write_files_atomically(const std::vector<OutputFile>& files) {
  std::vector<fs::path> targets;
  for (const OutputFile& f : files) {
    const fs::path target = check_output_path(f.path, OutputKind::File);
    if (std::find(targets.begin(), targets.end(), target) != targets.end())
      fail(f.path, "is named twice as an output; each output needs its own path");
    targets.push_back(target);
  }
  std::vector<fs::path> tmps;
  try {
    for (size_t i = 0; i < files.size(); ++i) {
      tmps.push_back(temporary_sibling(targets[i]));
      run_writer(files[i].path, files[i].write, tmps[i]);
    }
    commit_all(files, targets, tmps);
  } catch (...) {
    remove_quietly(tmps);
    throw;
  }
}

void write_text_file(const fs::path& path, const std::string& text) {
  write_atomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw input_error(path.string(), "", "cannot write file");
  });
}

std::string read_text_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::error_code ec;
    const bool exists = fs::symlink_status(path, ec).type() != fs::file_type::not_found;
    throw input_error(path.string(), "", exists ? "cannot read file" : "no such file");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace inspect3d
