// check_output_path: the one output-path policy of inspect3d
// (include/inspect3d/core/atomic_file.hpp). An output path is the user's folder: outputs are
// replaced as a whole, so the policy refuses every path whose replacement could delete something
// inspect3d did not write.
#include <unistd.h>

#include <algorithm>

#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void refuse(const fs::path& path, const std::string& why) {
  throw input_error(path.string(), "", why);
}

std::string quoted(const fs::path& p) {
  std::string q(1, '\'');  // not "'" + s + "'": GCC 12 warns (-Wrestrict, a false positive)
  return q.append(p.string()).append(1, '\'');
}

// "/a/b/" -> "/a/b", so that paths compare component by component.
fs::path without_trailing_separator(fs::path p) {
  while (p.has_relative_path() && p.filename().empty()) p = p.parent_path();
  return p;
}

// Absolute, with every symbolic link and `..` resolved as the OS would (weakly_canonical), or an
// empty path with `ec` set.
fs::path resolve(const fs::path& p, std::error_code& ec) {
  const fs::path abs = fs::absolute(p, ec);
  if (ec) return {};
  const fs::path r = fs::weakly_canonical(abs, ec);
  return ec ? fs::path() : without_trailing_separator(r);
}

fs::path resolve_or_refuse(const fs::path& shown, const fs::path& p) {
  std::error_code ec;
  fs::path r = resolve(p, ec);
  if (ec) refuse(shown, "cannot resolve " + quoted(p) + ": " + ec.message());
  return r;
}

// True when `a` is `b` or one of its parents (both resolved).
bool is_same_or_parent(const fs::path& a, const fs::path& b) {
  auto bi = b.begin();
  for (auto ai = a.begin(); ai != a.end(); ++ai, ++bi)
    if (bi == b.end() || *ai != *bi) return false;
  return true;
}

void refuse_working_directory(const fs::path& shown, const fs::path& resolved, OutputKind kind) {
  std::error_code ec;
  const fs::path here = fs::current_path(ec);  // fails when the working directory was deleted
  const fs::path cwd = ec ? fs::path() : resolve(here, ec);
  if (ec) refuse(shown, "cannot resolve the working directory: " + ec.message());
  if (!is_same_or_parent(resolved, cwd)) return;
  refuse(shown, std::string(resolved == cwd ? "is the working directory"
                                            : "is a parent of the working directory") +
                    " (" + resolved.string() +
                    "); an output replaces its path as a whole, so name " +
                    (kind == OutputKind::File ? "a file, e.g. -o ./out.ply"
                                              : "a new or empty directory, e.g. -o ./out"));
}

void refuse_inputs(const fs::path& shown, const fs::path& resolved,
                   const std::vector<fs::path>& inputs) {
  for (const fs::path& input : inputs) {
    std::error_code ec;
    if (input.empty() || fs::symlink_status(input, ec).type() == fs::file_type::not_found) continue;
    const fs::path r = resolve(input, ec);
    if (ec || !is_same_or_parent(resolved, r)) continue;  // unresolvable: its reader reports it
    refuse(shown, (resolved == r ? "is the input " : "contains the input ") + quoted(input) +
                      "; writing it would destroy the input: name an output outside the inputs");
  }
}

// Where the output goes: the parent with its links resolved, the last component as given (so a
// link named as an output is replaced, never followed). `.`/`..` as the last component name a
// directory, not an entry in one: use the resolved path itself.
fs::path write_location(const fs::path& shown, const fs::path& path, const fs::path& resolved) {
  std::error_code ec;
  const fs::path abs = without_trailing_separator(fs::absolute(path, ec));
  if (ec) refuse(shown, "cannot make the path absolute: " + ec.message());
  const fs::path name = abs.filename();
  if (name.empty() || name == "." || name == "..") return resolved;
  return resolve_or_refuse(shown, abs.parent_path()) / name;
}

void check_parent(const fs::path& shown, const fs::path& parent) {
  std::error_code ec;
  const fs::file_status st = fs::status(parent, ec);
  if (st.type() == fs::file_type::not_found)
    refuse(shown, "output directory does not exist (" + parent.string() + "); create it first");
  if (ec)
    refuse(shown, "cannot inspect the parent directory " + quoted(parent) + ": " + ec.message());
  if (!fs::is_directory(st)) refuse(shown, "the parent " + quoted(parent) + " is not a directory");
  if (::access(parent.c_str(), W_OK | X_OK) != 0)
    refuse(shown, "the parent directory " + quoted(parent) + " is not writable");
}

void check_file_target(const fs::path& shown, const fs::path& target) {
  std::error_code ec;
  const fs::file_status st = fs::status(target, ec);  // a link to a regular file is fine
  if (st.type() == fs::file_type::not_found) return;  // new, or a dangling link (replaced)
  if (ec) refuse(shown, "cannot inspect it: " + ec.message());
  if (fs::is_directory(st))
    refuse(shown,
           "is an existing directory, and a file output never replaces a directory: name a file");
  if (!fs::is_regular_file(st))
    refuse(shown, "exists and is not a regular file (a device, pipe or socket): name a file");
}

bool holds_marker(const fs::path& dir) {
  std::error_code ec;
  return fs::symlink_status(dir / kOutputMarker, ec).type() == fs::file_type::regular;
}

void check_directory_target(const fs::path& shown, const fs::path& target) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(target, ec);
  if (st.type() == fs::file_type::not_found) return;
  if (ec) refuse(shown, "cannot inspect it: " + ec.message());
  if (fs::is_symlink(st))
    refuse(shown,
           "is a symbolic link, and a directory output never replaces a link: name the "
           "directory itself, or a new one");
  if (!fs::is_directory(st))
    refuse(shown,
           "is an existing file, and a directory output never replaces a file: name a new or "
           "empty directory");
  const bool empty = fs::is_empty(target, ec);
  if (ec) refuse(shown, "cannot list it: " + ec.message());
  if (empty || holds_marker(target)) return;
  refuse(shown, "is a non-empty directory that inspect3d did not write (it has no " +
                    std::string(kOutputMarker) +
                    " file), so it is left alone: name a new or empty directory, or remove it "
                    "yourself");
}

}  // namespace

fs::path check_output_path(const fs::path& path, OutputKind kind,
                           const std::vector<fs::path>& inputs) {
  if (path.empty()) throw InputError("output path: is empty");
  const fs::path resolved = resolve_or_refuse(path, path);
  refuse_working_directory(path, resolved, kind);
  refuse_inputs(path, resolved, inputs);
  const fs::path target = write_location(path, path, resolved);
  check_parent(path, target.parent_path());
  if (kind == OutputKind::File)
    check_file_target(path, target);
  else
    check_directory_target(path, target);
  return target;
}

}  // namespace inspect3d
