// What a flight leaves behind: summary.json, CSV logs and the flight picture.
#include <mavplan/executive/mission.hpp>
#include <mavplan/stats.hpp>
#include <mavplan/svg.hpp>

#include <mavplan/json_number.hpp>

#include "record_csv.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace mavplan::executive {

namespace {

std::ofstream openOut(const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  f << std::setprecision(9);
  return f;
}

}  // namespace

namespace {
nlohmann::json percentilesJson(const Percentiles& p) {
  return {
      {"p50", jsonNumber(p.p50)}, {"p99", jsonNumber(p.p99)}, {"max", jsonNumber(p.max)}, {"count", p.count}};
}
}  // namespace

std::string summaryJson(const MissionResult& r) {
  nlohmann::json j;
  j["mission"] = r.name;
  j["planner"] = r.planner_id;
  j["map"] = r.map_type;
  j["seed"] = r.seed;
  j["speed"] = r.speed;
  j["reached_goal"] = r.reached_goal;
  j["collisions"] = r.collisions;
  j["min_clearance_m"] = jsonNumber(r.min_clearance_m);
  j["flight_time_s"] = jsonNumber(r.flight_time_s);
  j["distance_m"] = jsonNumber(r.distance_m);
  j["replans"] = r.replans;
  j["replan_failures"] = r.replan_failures;
  j["timed_replans"] = r.run.timed_replans;
  j["waited_s"] = jsonNumber(r.run.waited_s);
  j["retreat_replans"] = r.run.retreat_replans;
  j["replan_latency_ms"] = {{"p50", jsonNumber(r.replan_latency_ms.p50)},
                            {"p99", jsonNumber(r.replan_latency_ms.p99)},
                            {"max", jsonNumber(r.replan_latency_ms.max)},
                            {"count", r.replan_latency_ms.count}};
  j["request_latency_ms"] = {{"p50", jsonNumber(r.request_latency_ms.p50)},
                             {"p99", jsonNumber(r.request_latency_ms.p99)},
                             {"max", jsonNumber(r.request_latency_ms.max)},
                             {"count", r.request_latency_ms.count}};
  j["planner_time_ms"] = {{"p50", jsonNumber(r.planner_time_ms.p50)},
                          {"p99", jsonNumber(r.planner_time_ms.p99)},
                          {"max", jsonNumber(r.planner_time_ms.max)},
                          {"count", r.planner_time_ms.count}};
  j["contacts"] = nlohmann::json::array();
  for (const GroundTruth::Contact& c : r.contacts)
    j["contacts"].push_back(
        {{"t_s", jsonNumber(c.t_s)},
         {"obstacle", c.obstacle},
         {"position_m",
          {jsonNumber(c.position.x()), jsonNumber(c.position.y()), jsonNumber(c.position.z())}}});
  j["path_cost"] = jsonNumber(r.path_cost);
  j["command_rate_hz"] = jsonNumber(r.command_rate_hz);
  j["estimator_cycle_ms"] = percentilesJson(r.estimator_cycle_ms);
  j["cross_track_m"] = percentilesJson(r.cross_track_m);
  if (r.prediction) {  // the tracker's predicted displacement against the simulator's truth
    nlohmann::json& p = j["prediction_error_m"];
    for (std::size_t h = 0; h < PredictionScore::kHorizonsS.size(); ++h) {
      const Percentiles& e = r.prediction->error_m[h];
      const std::string key = std::to_string(static_cast<int>(PredictionScore::kHorizonsS[h])) + "s";
      p[key] = percentilesJson(e);
      p["steady"][key] = percentilesJson(r.prediction->steady_error_m[h]);
    }
    p["matched_tracks"] = r.prediction->matched_tracks;
    p["phantom_tracks"] = r.prediction->phantom_tracks;
  }
  j["clouds"] = r.run.clouds;
  j["cloud_to_map_ms"] = percentilesJson(r.run.cloud_to_map_ms);
  j["process_cpu_s"] = jsonNumber(r.process_cpu_s);
  j["drone_counters"] = nlohmann::json::object();
  for (const auto& [name, value] : r.drone_counters) j["drone_counters"][name] = value;
  j["final_state"] = r.final_state;
  j["reason"] = r.reason;
  j["safe_speed_mps"] = jsonNumber(r.safe_speed_mps);
  j["warnings"] = r.warnings;
  j["target_length_m"] = jsonNumber(pathLength(r.run.target));
  return j.dump(2) + "\n";
}

void writeMissionOutputs(const MissionResult& r, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir + ": " + ec.message());
  {
    auto f = openOut(dir + "/summary.json");
    f << summaryJson(r);
  }
  if (!r.record_streamed) {
    auto trajectory = openOut(dir + "/trajectory.csv");
    trajectory << csv::kTrajectoryHeader;
    for (const auto& s : r.run.trajectory) csv::row(trajectory, s);
    auto commands = openOut(dir + "/commands.csv");
    commands << csv::kCommandsHeader;
    for (const auto& c : r.run.commands) csv::row(commands, c);
    auto cycles = openOut(dir + "/cycles.csv");
    cycles << csv::kCyclesHeader;
    for (const auto& c : r.run.cycles) csv::row(cycles, c);
    auto events = openOut(dir + "/events.csv");
    events << csv::kEventsHeader;
    for (const auto& e : r.run.events) csv::row(events, e);
  }
  {
    auto f = openOut(dir + "/target.csv");
    f << "x_m,y_m,z_m\n";
    for (const Vec3& p : r.run.target) f << p.x() << ',' << p.y() << ',' << p.z() << '\n';
  }
  if (r.sketch) {
    auto f = openOut(dir + "/moving_tracks.csv");
    f << "obstacle,index,x_m,y_m,z_m\n";  // one point per track_interval_s of the simulator, thinned evenly
                                          // on long flights
    for (std::size_t k = 0; k < r.sketch->moving_tracks.size(); ++k)
      for (std::size_t i = 0; i < r.sketch->moving_tracks[k].size(); ++i) {
        const Vec3& p = r.sketch->moving_tracks[k][i];
        f << k << ',' << i << ',' << p.x() << ',' << p.y() << ',' << p.z() << '\n';
      }
  }
  writeFlightSvg(r, dir + "/flight.svg");
}

void writeFlightSvg(const MissionResult& r, const std::string& path) {
  // The drawing extent: the target and the flown path, plus a margin (a forest's bounds may be
  // far larger than the flight).
  Aabb box{r.run.target.empty() ? Vec3::Zero() : r.run.target.front(), Vec3::Zero()};
  box.max = box.min;
  auto grow = [&](const Vec3& p) {
    box.min = box.min.cwiseMin(p);
    box.max = box.max.cwiseMax(p);
  };
  for (const Vec3& p : r.run.target) grow(p);
  for (const auto& s : r.run.trajectory) grow(s.position);
  if (r.sketch)
    for (const auto& track : r.sketch->moving_tracks)
      for (const Vec3& p : track) grow(Vec3(p.x(), p.y(), box.min.z()));
  box.min -= Vec3(6, 6, 0);
  box.max += Vec3(6, 6, 2);
  box.min.z() = std::min(box.min.z(), 0.0);
  const double width_px = 1100, margin = 40;
  const double sx = (width_px - 2 * margin) / std::max(1e-6, box.max.x() - box.min.x());
  const double top_h = sx * (box.max.y() - box.min.y()), side_h = sx * (box.max.z() - box.min.z());
  const double height_px = top_h + side_h + 3 * margin + 30;
  SvgDocument svg(width_px, height_px);
  svg.rect(0, 0, width_px, height_px, R"(fill="white")");
  const double top_y0 = margin + 10, side_y0 = top_y0 + top_h + margin;
  auto top = [&](const Vec3& p) {
    return std::make_pair(margin + sx * (p.x() - box.min.x()), top_y0 + sx * (box.max.y() - p.y()));
  };
  auto side = [&](const Vec3& p) {
    return std::make_pair(margin + sx * (p.x() - box.min.x()), side_y0 + sx * (box.max.z() - p.z()));
  };
  auto inside = [&](const Vec3& c, double r_m) {
    return c.x() + r_m >= box.min.x() && c.x() - r_m <= box.max.x() && c.y() + r_m >= box.min.y() &&
           c.y() - r_m <= box.max.y();
  };
  std::ostringstream title;
  title << r.name << " — planner " << r.planner_id << ", map " << r.map_type << ", seed " << r.seed << ": "
        << (r.reached_goal ? "goal reached" : "goal NOT reached") << ", " << r.collisions << " collisions, "
        << r.replans << " replans";
  svg.text(margin, 22, title.str(), R"(font-family="sans-serif" font-size="14")");
  svg.rect(margin, top_y0, width_px - 2 * margin, top_h, R"(fill="none" stroke="#999")");
  svg.rect(margin, side_y0, width_px - 2 * margin, side_h, R"(fill="none" stroke="#999")");
  svg.text(margin + 4, top_y0 + 14, "top view (x-y)",
           R"(font-family="sans-serif" font-size="11" fill="#555")");
  svg.text(margin + 4, side_y0 + 14, "side view (x-z)",
           R"(font-family="sans-serif" font-size="11" fill="#555")");
  const std::string obstacle = R"(fill="#8c6d46" fill-opacity="0.7" stroke="none")";
  const std::string mover = R"(fill="#d62728" fill-opacity="0.5" stroke="none")";
  auto shape = [&](const WorldSketch::Shape& s, const std::string& style) {
    const double r_m = s.type == WorldSketch::Shape::Type::Box ? 0.5 * s.size_m.head<2>().norm() : s.radius_m;
    if (!inside(s.center, r_m)) return;
    if (s.type == WorldSketch::Shape::Type::Box) {
      const Vec3 lo = s.center - 0.5 * s.size_m, hi = s.center + 0.5 * s.size_m;
      const double top_z = std::min(hi.z(), box.max.z());  // clipped to the side view
      const auto a = top(Vec3(lo.x(), hi.y(), 0)), b = side(Vec3(lo.x(), 0, top_z));
      svg.rect(a.first, a.second, sx * s.size_m.x(), sx * s.size_m.y(), style);
      svg.rect(b.first, b.second, sx * s.size_m.x(), sx * std::max(0.0, top_z - lo.z()), style);
    } else {
      const auto a = top(s.center);
      svg.circle(a.first, a.second, std::max(1.0, sx * s.radius_m), style);
      if (s.type == WorldSketch::Shape::Type::Sphere) {
        const auto b = side(s.center);
        svg.circle(b.first, b.second, std::max(1.0, sx * s.radius_m), style);
      } else {
        const double top_z = std::min(s.center.z() + 0.5 * s.height_m, box.max.z());
        const double bottom_z = s.center.z() - 0.5 * s.height_m;
        const auto b = side(Vec3(s.center.x() - s.radius_m, 0, top_z));
        svg.rect(b.first, b.second, 2 * sx * s.radius_m, sx * std::max(0.0, top_z - bottom_z), style);
      }
    }
  };
  if (r.sketch) {
    for (const auto& s : r.sketch->static_obstacles) shape(s, obstacle);
    for (const auto& track : r.sketch->moving_tracks) {
      std::vector<std::pair<double, double>> t, sd;
      for (const Vec3& p : track) t.push_back(top(p)), sd.push_back(side(p));
      svg.polyline(t, R"(fill="none" stroke="#d62728" stroke-width="1" stroke-dasharray="3,3")");
      svg.polyline(sd, R"(fill="none" stroke="#d62728" stroke-width="1" stroke-dasharray="3,3")");
    }
    for (const auto& s : r.sketch->moving_obstacles) shape(s, mover);
  }
  auto draw = [&](const Path3& p, const std::string& style) {
    std::vector<std::pair<double, double>> t, sd;
    for (const Vec3& q : p) t.push_back(top(q)), sd.push_back(side(q));
    svg.polyline(t, style);
    svg.polyline(sd, style);
  };
  draw(r.run.target, R"(fill="none" stroke="#1f77b4" stroke-width="2")");
  for (const auto& rp : r.run.replans)
    if (rp.solved) draw(rp.path, R"(fill="none" stroke="#2ca02c" stroke-width="1.5")");
  Path3 flown;
  for (const auto& s : r.run.trajectory) flown.push_back(s.position);
  draw(flown, R"(fill="none" stroke="#ff7f0e" stroke-width="1.5")");
  // Legend.
  const double ly = height_px - 14;
  const std::vector<std::pair<std::string, std::string>> legend{{"#1f77b4", "target T_target"},
                                                                {"#2ca02c", "replanned T_projected"},
                                                                {"#ff7f0e", "flown path"},
                                                                {"#8c6d46", "static obstacles"},
                                                                {"#d62728", "moving obstacles and tracks"}};
  double lx = margin;
  for (const auto& [colour, label] : legend) {
    svg.line(lx, ly - 4, lx + 18, ly - 4, "stroke=\"" + colour + "\" stroke-width=\"3\"");
    svg.text(lx + 22, ly, label, R"(font-family="sans-serif" font-size="11")");
    lx += 200;
  }
  svg.save(path);
}

}  // namespace mavplan::executive
