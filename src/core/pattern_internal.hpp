#pragma once
#include <vector>

#include "inspect3d/core/pattern.hpp"

namespace inspect3d {
/// Frames of the strip_edge and line_shift families (pattern_edges.cpp).
void append_edge_family_frames(const SequenceSpec& s, std::vector<FrameSpec>& out);

/// Every field of `s` within the ranges of core/limits.hpp and its family's rules; projector
/// sizes may still be 0 (= taken from the rig later). InputError "sequence.<field>: ..."
/// (pattern_checks.cpp).
void check_sequence_fields(const SequenceSpec& s);
/// Projector size set (> 0) and within kMaxImagePixels (pattern_checks.cpp).
void check_sequence_size(const SequenceSpec& s);
}  // namespace inspect3d
