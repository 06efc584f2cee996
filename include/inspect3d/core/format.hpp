#pragma once
// Numbers in messages for people: the digits that matter, no trailing zeros ("0.5 DN", "5",
// "1.25e-05"), where std::to_string(double) writes "0.500000" and "0.000013".
#include <cstdio>
#include <string>

namespace inspect3d {

/// `value` with at most `significant` significant digits (printf's %g).
[[nodiscard]] inline std::string format_number(double value, int significant = 6) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", significant, value);
  return buf;
}

}  // namespace inspect3d
