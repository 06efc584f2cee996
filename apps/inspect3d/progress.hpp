#pragma once
// The CLI's progress display: one line on stderr ("  simulate: frame 12/46"), rewritten in place
// with '\r', for every long loop of every command (simulate's frames and views, model and
// library builds, calibrate's poses, the experiments' scans). Shown only when stderr is a
// terminal and --quiet is not given, so logs, pipes and tests get none of it. Library loops
// report through their optional callbacks (e.g. reg::ModelProgress); this class draws them.
#include <cstdio>
#include <functional>
#include <mutex>
#include <ostream>
#include <streambuf>
#include <string>

namespace inspect3d::cli {

class Progress {
 public:
  /// `label` starts the line; shown when !quiet and stderr is a terminal (isatty).
  Progress(std::string label, bool quiet);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  [[nodiscard]] bool enabled() const { return enabled_; }

  /// Redraws "  <label>: <what> <done>/<total>" (total <= 0: "<done>"). Thread-safe.
  void update(long done, long total, const std::string& what = {});
  /// Counts one more unit of `what` (a counter without a total, e.g. an experiment's scans).
  void tick(const std::string& what);
  /// Clears the line (so what follows starts on a clean line); later updates draw again.
  void clear();

  /// update() as a callback for library loops: void(int done, int total).
  [[nodiscard]] std::function<void(int, int)> callback(const std::string& what);

 private:
  void draw(const std::string& text);

  std::string label_;
  bool enabled_ = false;
  std::mutex mutex_;
  size_t drawn_ = 0;  ///< characters of the line on screen (0: nothing drawn)
  long ticks_ = 0;
  std::string tick_what_;
};

/// An ostream onto `target`'s buffer that clears `progress`'s line before each line it writes,
/// so log lines (on stdout) and the progress line (on stderr) do not run into each other.
class ProgressAwareStream : public std::ostream {
 public:
  ProgressAwareStream(std::ostream& target, Progress& progress);

 private:
  class Buf : public std::streambuf {
   public:
    Buf(std::streambuf* target, Progress& progress) : target_(target), progress_(progress) {}

   protected:
    int_type overflow(int_type c) override;
    int sync() override { return target_->pubsync(); }

   private:
    std::streambuf* target_;
    Progress& progress_;
    bool line_start_ = true;
  };
  Buf buf_;
};

}  // namespace inspect3d::cli
