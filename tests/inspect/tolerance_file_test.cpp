#include "inspect3d/inspect/tolerance_file.hpp"

#include <gtest/gtest.h>

#include "inspect3d/core/error.hpp"

namespace inspect3d::inspect {
namespace {

using nlohmann::json;

TEST(TolerancePlan, ParsesBandsRegionsAndExclusions) {
  const json j = json::parse(R"({
    "tolerance_mm": {"lower": -0.02, "upper": 0.08},
    "regions": [{"name": "seal", "box_mm": {"min": [0, 0, 0], "max": [1, 2, 3]},
                 "tolerance_mm": 0.01}],
    "exclusions": [{"name": "clamp", "box_mm": {"min": [-5, -5, -5], "max": [-4, -4, -4]}}]})");
  const TolerancePlan p = parse_tolerance_plan(j, "t.json");
  ASSERT_TRUE(p.tolerance);
  EXPECT_EQ(p.tolerance->lower_mm, -0.02);
  EXPECT_EQ(p.tolerance->upper_mm, 0.08);
  ASSERT_EQ(p.regions.size(), 1u);
  EXPECT_EQ(p.regions[0].name, "seal");
  EXPECT_EQ(p.regions[0].tolerance.upper_mm, 0.01);
  EXPECT_TRUE(p.regions[0].box.contains(Eigen::Vector3d(0.5, 1, 2)));
  ASSERT_EQ(p.exclusions.size(), 1u);
  EXPECT_EQ(p.exclusion_names[0], "clamp");
}

void expect_error(const std::string& text, const std::string& field) {
  try {
    (void)parse_tolerance_plan(json::parse(text), "t.json");
    FAIL() << text;
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("t.json"), std::string::npos) << m;
    EXPECT_NE(m.find(field), std::string::npos) << m;
  }
}

TEST(TolerancePlan, ErrorsNameTheFileAndField) {
  expect_error(R"([1])", "top level");
  expect_error(R"({"tolerance": 0.1})", "tolerance");
  expect_error(R"({"tolerance_mm": -0.1})", "tolerance_mm");
  expect_error(R"({"tolerance_mm": {"lower": 0.1, "upper": -0.1}})", "tolerance_mm");
  expect_error(R"({"tolerance_mm": {"lower": -0.1}})", "upper");
  expect_error(R"({"regions": [{"box_mm": {"min": [0,0,0], "max": [1,1,1]}}]})",
               "regions[0].tolerance_mm");
  expect_error(R"({"regions": [{"box_mm": {"min": [2,0,0], "max": [1,1,1]}, "tolerance_mm": 1}]})",
               "regions[0].box_mm");
  expect_error(R"({"exclusions": {"a": 1}})", "exclusions");
  expect_error(R"({"exclusions": [{"box_mm": {"min": [0,0], "max": [1,1,1]}}]})",
               "exclusions[0].box_mm.min");
}

}  // namespace
}  // namespace inspect3d::inspect
