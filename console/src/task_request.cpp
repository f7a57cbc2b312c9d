#include "ferro/console/task_request.hpp"

#include <cmath>

#include <fmt/format.h>

namespace ferro::console {
namespace {

constexpr double kMPerMm = 1e-3;
constexpr double kRadPerDeg = M_PI / 180.0;
/// Bounds of what a request may say: a pace the droplet can keep, a stretch the field can give.
constexpr double kMaxSpeedMmS = 20.0;
constexpr double kMaxSigma = 4.0;

[[noreturn]] void fail(const std::string& field, const std::string& expected) {
  throw TaskError(field + ": expected " + expected);
}

double number(const nlohmann::json& j, const std::string& field, double lo, double hi) {
  if (!j.is_number()) fail(field, "a number");
  const double v = j.get<double>();
  if (!std::isfinite(v) || v < lo || v > hi) {
    fail(field, fmt::format("a number in [{}, {}]", lo, hi));
  }
  return v;
}

Vec2 pair(const nlohmann::json& j, const std::string& field) {
  if (!j.is_array() || j.size() != 2) fail(field, "[x, y]");
  constexpr double kAny = 1e6;
  return Vec2(number(j[0], field + "[0]", -kAny, kAny), number(j[1], field + "[1]", -kAny, kAny));
}

/// A point given in mm (`<name>_mm`) or in image pixels (`<name>_px`).
Vec2 point(const nlohmann::json& body, const std::string& name, const estimation::CameraModel& camera) {
  const bool mm = body.contains(name + "_mm");
  const bool px = body.contains(name + "_px");
  if (mm == px) fail(name + "_mm", "one of " + name + "_mm and " + name + "_px");
  return mm ? Vec2(pair(body[name + "_mm"], name + "_mm") * kMPerMm)
            : camera.toWorld(pair(body[name + "_px"], name + "_px"));
}

std::vector<Vec2> points(const nlohmann::json& body, const estimation::CameraModel& camera) {
  const bool mm = body.contains("points_mm");
  if (mm == body.contains("points_px")) fail("points_mm", "one of points_mm and points_px");
  const std::string field = mm ? "points_mm" : "points_px";
  const nlohmann::json& list = body[field];
  if (!list.is_array() || list.empty() || list.size() > kMaxTaskPoints) {
    fail(field, fmt::format("a list of 1 to {} points", kMaxTaskPoints));
  }
  std::vector<Vec2> out;
  out.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    const Vec2 p = pair(list[i], fmt::format("{}[{}]", field, i));
    out.push_back(mm ? Vec2(p * kMPerMm) : camera.toWorld(p));
  }
  return out;
}

control::DeformationSpec deformation(const nlohmann::json& body) {
  control::DeformationSpec spec;
  if (!body.contains("deformation")) return spec;
  const nlohmann::json& d = body["deformation"];
  if (!d.is_object()) fail("deformation", "an object {mode, sigma, angle_deg, tolerance_deg}");
  for (const auto& item : d.items()) {
    if (item.key() != "mode" && item.key() != "sigma" && item.key() != "angle_deg" && item.key() != "tolerance_deg") {
      fail("deformation." + item.key(), "one of mode, sigma, angle_deg, tolerance_deg (unknown key)");
    }
  }
  const std::string mode = d.value("mode", "none");
  if (mode == "none") return spec;
  if (mode == "radial") {
    spec.mode = control::DeformationMode::kRadial;
  } else if (mode == "tangential") {
    spec.mode = control::DeformationMode::kTangential;
  } else if (mode == "fixed") {
    spec.mode = control::DeformationMode::kFixed;
  } else {
    fail("deformation.mode", "none, radial, tangential or fixed");
  }
  spec.sigma = d.contains("sigma") ? number(d["sigma"], "deformation.sigma", 1.0, kMaxSigma) : 2.0;
  if (spec.mode == control::DeformationMode::kFixed) {
    spec.angle_rad =
        number(d.value("angle_deg", nlohmann::json(0.0)), "deformation.angle_deg", -360.0, 360.0) * kRadPerDeg;
  }
  // As a scenario's (docs/inputs.md): how far the NMPC may let the axis be off.
  if (d.contains("tolerance_deg")) {
    spec.tolerance_rad = number(d["tolerance_deg"], "deformation.tolerance_deg", 0.1, 45.0) * kRadPerDeg;
  }
  return spec;
}

void allowOnly(const nlohmann::json& body, const std::vector<std::string>& keys) {
  for (const auto& item : body.items()) {
    bool known = false;
    for (const std::string& k : keys) known |= item.key() == k;
    if (!known)
      fail(
          item.key(), "not this key (this task takes: " + [&] {
            std::string list;
            for (const std::string& k : keys) list += (list.empty() ? "" : ", ") + k;
            return list;
          }() + ")");
  }
}

}  // namespace

const char* toString(TaskKind kind) {
  switch (kind) {
    case TaskKind::kTransport:
      return "transport";
    case TaskKind::kMove:
      return "move";
    case TaskKind::kTrack:
      return "track";
    case TaskKind::kHold:
      return "hold";
    case TaskKind::kScenario:
      return "scenario";
  }
  return "unknown";
}

TaskRequest parseTaskRequest(const nlohmann::json& body, const estimation::CameraModel& camera) {
  if (!body.is_object()) throw TaskError("the task: expected a JSON object");
  TaskRequest r;
  // The scenario file's form has a path section; the relative forms do not.
  if (body.contains("path")) {
    r.kind = TaskKind::kScenario;
    r.scenario_task = body;
    return r;
  }
  if (!body.contains("kind") || !body["kind"].is_string()) fail("kind", "one of transport, move, track, hold");
  const std::string kind = body["kind"].get<std::string>();
  const auto speed = [&] {
    return body.contains("speed_mm_s") ? number(body["speed_mm_s"], "speed_mm_s", 0.05, kMaxSpeedMmS) * kMPerMm : 0.0;
  };
  if (kind == "transport") {
    allowOnly(body, {"kind", "ball", "to_mm", "to_px", "speed_mm_s"});
    r.kind = TaskKind::kTransport;
    r.ball = body.contains("ball") ? static_cast<int>(number(body["ball"], "ball", 0.0, 1e3)) : 0;
    if (body.contains("ball") && body["ball"].get<double>() != r.ball) fail("ball", "a whole number");
    r.to_m = point(body, "to", camera);
    r.speed_m_s = speed();
  } else if (kind == "move") {
    allowOnly(body, {"kind", "to_mm", "to_px", "speed_mm_s", "deformation"});
    r.kind = TaskKind::kMove;
    r.to_m = point(body, "to", camera);
    r.speed_m_s = speed();
    r.deformation = deformation(body);
  } else if (kind == "track") {
    allowOnly(body, {"kind", "points_mm", "points_px", "closed", "speed_mm_s", "deformation"});
    r.kind = TaskKind::kTrack;
    r.points_m = points(body, camera);
    if (body.contains("closed")) {
      if (!body["closed"].is_boolean()) fail("closed", "true or false");
      r.closed = body["closed"].get<bool>();
    }
    r.speed_m_s = speed();
    r.deformation = deformation(body);
  } else if (kind == "hold") {
    allowOnly(body, {"kind", "deformation"});
    r.kind = TaskKind::kHold;
    r.deformation = deformation(body);
  } else {
    fail("kind", "one of transport, move, track, hold (got '" + kind + "')");
  }
  return r;
}

}  // namespace ferro::console
