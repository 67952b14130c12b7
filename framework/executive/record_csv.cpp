#include "record_csv.hpp"

#include <cmath>

namespace mavplan::executive::csv {

void row(std::ostream& f, const TrajectorySample& s) {
  f << s.t_s << ',' << s.position.x() << ',' << s.position.y() << ',' << s.position.z() << ','
    << s.velocity_mps.x() << ',' << s.velocity_mps.y() << ',' << s.velocity_mps.z() << ',' << s.yaw_rad
    << '\n';
}

void row(std::ostream& f, const CommandSample& c) {
  f << c.t_s << ',' << c.command.velocity_mps.x() << ',' << c.command.velocity_mps.y() << ','
    << c.command.velocity_mps.z() << ',' << c.command.yaw_rate_rps << ',' << toString(c.state) << ','
    << (c.hold ? 1 : 0) << '\n';
}

void row(std::ostream& f, const CycleSample& c) {
  f << c.t_s << ',' << c.wall_ms << ',';
  if (std::isfinite(c.cross_track_m)) f << c.cross_track_m;
  f << '\n';
}

void row(std::ostream& f, const ExecEvent& e) {
  f << e.t_s << ',' << e.type << ',';
  if (std::isfinite(e.latency_ms)) f << e.latency_ms;
  f << ',';
  if (std::isfinite(e.planner_time_ms)) f << e.planner_time_ms;
  f << ',' << field(e.detail) << '\n';
}

std::string field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace mavplan::executive::csv
