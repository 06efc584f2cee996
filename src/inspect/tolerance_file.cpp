#include "inspect3d/inspect/tolerance_file.hpp"

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/json_util.hpp"

namespace inspect3d::inspect {

namespace {

using nlohmann::json;

void only_keys(const json& j, std::initializer_list<const char*> keys, const std::string& where,
               const std::string& field) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const char* k : keys) known = known || it.key() == k;
    if (!known) throw input_error(where, field + it.key(), "unknown key");
  }
}

ToleranceBand band(const json& j, const std::string& where, const std::string& field) {
  ToleranceBand b;
  if (j.is_number()) {
    const double t = json_util::finite_number(j, where, field);
    if (!(t > 0)) throw input_error(where, field, "a symmetric tolerance must be > 0");
    return ToleranceBand::symmetric(t);
  }
  if (!j.is_object()) throw input_error(where, field, "expected a number or {lower, upper}");
  only_keys(j, {"lower", "upper"}, where, field + ".");
  b.lower_mm = json_util::finite_number(json_util::member(j, "lower", where, field), where,
                                        field + ".lower");
  b.upper_mm = json_util::finite_number(json_util::member(j, "upper", where, field), where,
                                        field + ".upper");
  if (!(b.lower_mm < b.upper_mm)) throw input_error(where, field, "needs lower < upper");
  return b;
}

Eigen::AlignedBox3d box(const json& j, const std::string& where, const std::string& field) {
  if (!j.is_object()) throw input_error(where, field, "expected {min: [x,y,z], max: [x,y,z]}");
  only_keys(j, {"min", "max"}, where, field + ".");
  const Eigen::Vector3d lo =
      json_util::vector3(json_util::member(j, "min", where, field), where, field + ".min");
  const Eigen::Vector3d hi =
      json_util::vector3(json_util::member(j, "max", where, field), where, field + ".max");
  if (!(lo.array() <= hi.array()).all()) throw input_error(where, field, "needs min <= max");
  return {lo, hi};
}

const json& array_member(const json& j, const char* key, const std::string& where) {
  const json& a = j.at(key);
  if (!a.is_array()) throw input_error(where, key, "expected an array");
  return a;
}

}  // namespace

TolerancePlan parse_tolerance_plan(const json& j, const std::string& where) {
  if (!j.is_object()) throw input_error(where, "(top level)", "expected an object");
  only_keys(j, {"tolerance_mm", "regions", "exclusions", "comment"}, where, "");
  TolerancePlan plan;
  if (j.contains("tolerance_mm"))
    plan.tolerance = band(j.at("tolerance_mm"), where, "tolerance_mm");
  if (j.contains("regions")) {
    const json& a = array_member(j, "regions", where);
    for (size_t k = 0; k < a.size(); ++k) {
      const std::string f = "regions[" + std::to_string(k) + "]";
      if (!a[k].is_object()) throw input_error(where, f, "expected an object");
      only_keys(a[k], {"name", "box_mm", "tolerance_mm"}, where, f + ".");
      ToleranceRegion r;
      r.name = a[k].contains("name") ? json_util::string(a[k].at("name"), where, f + ".name")
                                     : "region " + std::to_string(k + 1);
      r.box = box(json_util::member(a[k], "box_mm", where, f), where, f + ".box_mm");
      r.tolerance =
          band(json_util::member(a[k], "tolerance_mm", where, f), where, f + ".tolerance_mm");
      plan.regions.push_back(std::move(r));
    }
  }
  if (j.contains("exclusions")) {
    const json& a = array_member(j, "exclusions", where);
    for (size_t k = 0; k < a.size(); ++k) {
      const std::string f = "exclusions[" + std::to_string(k) + "]";
      if (!a[k].is_object()) throw input_error(where, f, "expected an object");
      only_keys(a[k], {"name", "box_mm"}, where, f + ".");
      plan.exclusions.push_back(
          box(json_util::member(a[k], "box_mm", where, f), where, f + ".box_mm"));
      plan.exclusion_names.push_back(
          a[k].contains("name") ? json_util::string(a[k].at("name"), where, f + ".name") : f);
    }
  }
  return plan;
}

TolerancePlan read_tolerance_plan(const std::filesystem::path& path) {
  return parse_tolerance_plan(json_util::load_file(path), path.string());
}

}  // namespace inspect3d::inspect
