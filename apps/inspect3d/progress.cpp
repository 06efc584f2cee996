#include "progress.hpp"

#include <unistd.h>

#include <utility>

namespace inspect3d::cli {

Progress::Progress(std::string label, bool quiet)
    : label_(std::move(label)), enabled_(!quiet && ::isatty(STDERR_FILENO) == 1) {}

Progress::~Progress() { clear(); }

namespace {
// "  <label>: <what> <done>[/<total>]" (appended piece by piece: GCC 12 warns, wrongly, about
// chains of operator+ on strings).
std::string line(const std::string& label, const std::string& what, long done, long total) {
  std::string text("  ");
  text.append(label).append(": ");
  if (!what.empty()) text.append(what).append(" ");
  text.append(std::to_string(done));
  if (total > 0) text.append("/").append(std::to_string(total));
  return text;
}
}  // namespace

void Progress::update(long done, long total, const std::string& what) {
  if (!enabled_) return;
  const std::lock_guard lock(mutex_);
  draw(line(label_, what, done, total));
}

void Progress::tick(const std::string& what) {
  if (!enabled_) return;
  const std::lock_guard lock(mutex_);
  if (what != tick_what_) ticks_ = 0, tick_what_ = what;
  draw(line(label_, what, ++ticks_, 0));
}

void Progress::clear() {
  if (!enabled_) return;
  const std::lock_guard lock(mutex_);
  if (drawn_ == 0) return;
  std::fprintf(stderr, "\r%*s\r", static_cast<int>(drawn_), "");
  std::fflush(stderr);
  drawn_ = 0;
}

std::function<void(int, int)> Progress::callback(const std::string& what) {
  return [this, what](int done, int total) { update(done, total, what); };
}

// Pads with spaces over what a longer previous line left on screen.
void Progress::draw(const std::string& text) {
  const int pad = drawn_ > text.size() ? static_cast<int>(drawn_ - text.size()) : 0;
  std::fprintf(stderr, "\r%s%*s", text.c_str(), pad, "");
  std::fflush(stderr);
  drawn_ = text.size() + static_cast<size_t>(pad);
}

ProgressAwareStream::ProgressAwareStream(std::ostream& target, Progress& progress)
    : std::ostream(nullptr), buf_(target.rdbuf(), progress) {
  rdbuf(&buf_);
}

ProgressAwareStream::Buf::int_type ProgressAwareStream::Buf::overflow(int_type c) {
  if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
  if (line_start_) {
    target_->pubsync();  // what came before reaches the terminal before the line is cleared
    progress_.clear();
  }
  line_start_ = traits_type::to_char_type(c) == '\n';
  return target_->sputc(traits_type::to_char_type(c));
}

}  // namespace inspect3d::cli
