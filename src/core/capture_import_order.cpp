// Order rules of capture import (core/capture_import.hpp): which frame of the sequence each file,
// in natural order, holds.
#include <fnmatch.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "inspect3d/core/capture_import.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d {

using nlohmann::json;

namespace {

std::string roles_left(const std::vector<FrameSpec>& generated, const std::vector<bool>& taken) {
  std::string s;
  for (size_t i = 0; i < generated.size(); ++i)
    if (!taken[i]) s += (s.empty() ? "" : ", ") + ("\"" + generated[i].role + "\"");
  return s.empty() ? "none" : s;
}

// The rules as an array of entries, whichever of the accepted shapes they come in.
json rule_entries(const json& rules, const std::string& where) {
  if (rules.is_null()) return json::array();
  if (rules.is_array()) return rules;
  if (rules.is_object()) {
    if (auto it = rules.find("order"); it != rules.end() && it->is_array()) return *it;
    if (auto it = rules.find("frames"); it != rules.end() && it->is_array()) return *it;
  }
  throw input_error(where, "order",
                    "expected an array of rules, or an object with \"order\" (rules) or "
                    "\"frames\" (frame formulas in file order)");
}

// Frames that one entry takes, in projection order, among those not taken yet.
std::vector<int> entry_frames(const json& e, const std::vector<FrameSpec>& generated,
                              const std::vector<bool>& taken, const std::string& where,
                              const std::string& field) {
  std::vector<int> out;
  if (e.is_string()) {
    const std::string glob = e.get<std::string>();
    for (size_t i = 0; i < generated.size(); ++i)
      if (!taken[i] && fnmatch(glob.c_str(), generated[i].role.c_str(), 0) == 0)
        out.push_back(static_cast<int>(i));
  } else if (e.is_number_integer()) {
    const long long i = e.get<long long>();
    if (i < 0 || i >= static_cast<long long>(generated.size()))
      throw input_error(where, field,
                        std::to_string(i) + " is no frame index of the sequence (0.." +
                            std::to_string(generated.size() - 1) + ")");
    if (!taken[i]) out.push_back(static_cast<int>(i));
  } else if (e.is_object()) {
    const FrameSpec f = frame_from_json(e, where + ": " + field);
    for (size_t i = 0; i < generated.size() && out.empty(); ++i)
      if (!taken[i] && same_formula(generated[i], f)) out.push_back(static_cast<int>(i));
  } else {
    throw input_error(where, field,
                      "expected a role glob (string), a frame index or a frame formula (object)");
  }
  return out;
}

}  // namespace

std::vector<std::string> split_list(const std::string& text, const std::string& where) {
  std::vector<std::string> out;
  if (text.empty()) return out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    if (item.empty()) throw input_error(where, "", "empty item in '" + text + "'");
    out.push_back(item);
  }
  if (text.back() == ',') throw input_error(where, "", "empty item in '" + text + "'");
  return out;
}

std::vector<int> frame_order(const std::vector<FrameSpec>& generated, const json& rules,
                             const std::string& where) {
  const json entries = rule_entries(rules, where);
  std::vector<int> order;
  if (entries.empty()) {
    for (size_t i = 0; i < generated.size(); ++i) order.push_back(static_cast<int>(i));
    return order;
  }
  std::vector<bool> taken(generated.size(), false);
  for (size_t r = 0; r < entries.size(); ++r) {
    const std::string field = "order[" + std::to_string(r) + "]";
    const std::vector<int> frames = entry_frames(entries[r], generated, taken, where, field);
    if (frames.empty())
      throw input_error(where, field,
                        entries[r].dump() + " takes no frame: none of the sequence's frames " +
                            "left matches it (left: " + roles_left(generated, taken) + ")");
    for (int i : frames) {
      taken[i] = true;
      order.push_back(i);
    }
  }
  if (order.size() != generated.size())
    throw input_error(where, "order",
                      "the rules take " + std::to_string(order.size()) + " of the sequence's " +
                          std::to_string(generated.size()) +
                          " frames; no rule takes: " + roles_left(generated, taken) +
                          " (end the rules with \"*\" to take the rest in projection order)");
  return order;
}

}  // namespace inspect3d
