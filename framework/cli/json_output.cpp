#include "json_output.hpp"

#include <nlohmann/json.hpp>

namespace mavplan::cli {

using json = nlohmann::ordered_json;

namespace {

json point(const Vec3& p) { return json::array({p.x(), p.y(), p.z()}); }

}  // namespace

std::string pluginsJson(const std::vector<PluginDescription>& plugins) {
  // The documented shape is a plain array of plugin objects; load failures go to stderr so the
  // array stays what scripts expect.
  json out = json::array();
  for (const auto& p : plugins) {
    json params = json::array();
    for (const auto& q : p.params)
      params.push_back({{"name", q.name},
                        {"type", q.type},
                        {"default", q.default_value},
                        {"unit", q.unit},
                        {"range", q.range},
                        {"description", q.description}});
    out.push_back({{"kind", p.kind},
                   {"type", p.type},
                   {"library", p.library},
                   {"description", p.description},
                   {"params", params}});
  }
  return out.dump(2);
}

std::string planResultJson(const PlanResult& r, const PlanningProblem& problem) {
  json waypoints = json::array();
  for (const auto& w : r.waypoints) waypoints.push_back(point(w));
  json smoothed = json::array();
  for (const auto& w : r.smoothed_waypoints) smoothed.push_back(point(w));
  json out = {{"problem", problem.source},
              {"planner", r.planner_id},
              {"type", r.planner_type},
              {"solved", r.solved},
              {"exact", r.exact},
              {"status", r.status},
              {"message", r.message},
              {"time_s", r.time_s},
              {"length_m", r.length_m},
              {"waypoints", waypoints},
              {"smoothing", r.metrics.smoothing},
              {"smoothed_length_m", r.metrics.smoothed_length_m},
              {"min_clearance_m", r.metrics.min_clearance_m},
              {"path_cost", r.metrics.path_cost},
              {"mean_deviation_m", r.metrics.mean_deviation_m},
              {"max_deviation_m", r.metrics.max_deviation_m},
              {"smoothed_waypoints", smoothed},
              {"seed", r.seed},
              {"sampler", r.sampler_id.empty() ? json(nullptr) : json(r.sampler_id)},
              {"sampler_samples", r.sampler_samples},
              {"start", point(problem.start)},
              {"goal", point(problem.goal)}};
  return out.dump(2);
}

std::string errorJson(const std::string& kind, const std::string& message) {
  return json({{"error", kind}, {"message", message}}).dump(2);
}

}  // namespace mavplan::cli
