#pragma once
// Text output of the cloud writers (PLY ascii, PCD ascii, XYZ, CSV), internal to inspect3d_core:
// numbers as the shortest text that reads back exactly, built in ~1 MiB pieces, each handed to
// the file writer when full, so a large cloud never needs a buffer of its size.
#include <string>

#include "core/io_detail.hpp"

namespace inspect3d::io_detail {

class TextBlocks {
 public:
  /// `separator` goes between the values of a line (' ' for PLY/PCD/XYZ, ',' for CSV).
  explicit TextBlocks(FileWriter& out, char separator = ' ') : out_(out), sep_(separator) {}
  ~TextBlocks() = default;
  TextBlocks(const TextBlocks&) = delete;
  TextBlocks& operator=(const TextBlocks&) = delete;

  void number(float v) {
    append_number(text_, v);
    text_ += sep_;
  }
  void number(double v) {
    append_number(text_, v);
    text_ += sep_;
  }
  void integer(long long v) {
    text_ += std::to_string(v);
    text_ += sep_;
  }
  /// Free text (a header line), written as given.
  void text(std::string_view s) { text_ += s; }
  /// Replaces the last separator by the end of the line.
  void end_line() {
    if (!text_.empty() && text_.back() == sep_) text_.back() = '\n';
    if (text_.size() > (size_t{1} << 20)) flush();
  }
  void flush() {
    out_.write(text_);
    text_.clear();
  }

 private:
  FileWriter& out_;
  char sep_;
  std::string text_;
};

}  // namespace inspect3d::io_detail
