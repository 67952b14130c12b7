#include "viz.hpp"

#include <algorithm>
#include <cmath>

namespace mavplan::ros1 {

namespace {
geometry_msgs::Point point(const Vec3& p) {
  geometry_msgs::Point q;
  q.x = p.x();
  q.y = p.y();
  q.z = p.z();
  return q;
}
constexpr double kMinMoverDiameterM = 0.1;
constexpr double kUnboundedHeightM = 4.0;
std_msgs::ColorRGBA rgba(float r, float g, float b, float a) {
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = a;
  return c;
}
}  // namespace

nav_msgs::Path toPathMsg(const Path3& path, const std::string& frame, const ros::Time& stamp) {
  nav_msgs::Path m;
  m.header.frame_id = frame;
  m.header.stamp = stamp;
  for (const Vec3& p : path) {
    geometry_msgs::PoseStamped s;
    s.header = m.header;
    s.pose.position = point(p);
    s.pose.orientation.w = 1.0;
    m.poses.push_back(s);
  }
  return m;
}

visualization_msgs::MarkerArray mapMarkers(const FlightView& v, const std::string& frame,
                                           const ros::Time& stamp) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame;
  m.header.stamp = stamp;
  m.ns = "instance_map";
  m.id = 0;
  m.type = visualization_msgs::Marker::CUBE_LIST;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  const double size = v.map_resolution_m > 0 ? v.map_resolution_m : 0.2;
  m.scale.x = m.scale.y = m.scale.z = size;
  m.color = rgba(0.55f, 0.43f, 0.27f, 0.8f);  // the flight picture's obstacle brown
  for (const Vec3& p : v.map_points) m.points.push_back(point(p));
  visualization_msgs::MarkerArray a;
  a.markers.push_back(m);
  return a;
}

visualization_msgs::MarkerArray moverMarkers(const FlightView& v, const std::string& frame,
                                             const ros::Time& stamp) {
  visualization_msgs::MarkerArray a;
  visualization_msgs::Marker clear;
  clear.header.frame_id = frame;
  clear.header.stamp = stamp;
  clear.ns = "movers";
  clear.action = visualization_msgs::Marker::DELETEALL;  // movers come and go
  // RViz (rviz::checkMarkerMsg) checks every marker of an array, this one too: a scale of 0 is
  // an error on the display, a colour of alpha 0 a warning.
  clear.pose.orientation.w = 1.0;
  clear.scale.x = clear.scale.y = clear.scale.z = 1.0;
  clear.color = rgba(0.84f, 0.15f, 0.16f, 1.0f);
  a.markers.push_back(clear);
  int id = 0;
  for (const FlightView::Mover& mv : v.movers) {
    visualization_msgs::Marker body;
    body.header = clear.header;
    body.ns = "movers";
    body.id = id++;
    body.type = visualization_msgs::Marker::CYLINDER;
    body.action = visualization_msgs::Marker::ADD;
    // A mover cut by the lidar's field of view has an unbounded height (z_min -inf, z_max +inf,
    // as the executive treats it): drawn from the ground, kUnboundedHeightM above what is known.
    const double z_lo = std::isfinite(mv.z_min) ? mv.z_min : 0.0;
    const double z_hi = std::isfinite(mv.z_max) ? mv.z_max : std::max(z_lo, 0.0) + kUnboundedHeightM;
    body.pose.position = point(Vec3(mv.center.x(), mv.center.y(), 0.5 * (z_lo + z_hi)));
    body.pose.orientation.w = 1.0;
    // A mover seen in one cell has radius 0 (its points' spread from their centroid): drawn as
    // at least a 0.1 m disc, as RViz refuses a scale of 0.
    body.scale.x = body.scale.y = std::max(kMinMoverDiameterM, 2 * mv.radius_m);
    body.scale.z = std::max(0.1, z_hi - z_lo);
    body.color = rgba(0.84f, 0.15f, 0.16f, 0.5f);
    if (!mv.center.allFinite() || !std::isfinite(mv.radius_m)) continue;  // RViz refuses the whole marker
    a.markers.push_back(body);
    if (!mv.velocity_mps.allFinite()) continue;  // no prediction to draw
    visualization_msgs::Marker arrow = body;
    arrow.id = id++;
    arrow.type = visualization_msgs::Marker::ARROW;
    arrow.pose = geometry_msgs::Pose();
    arrow.pose.orientation.w = 1.0;
    arrow.points = {point(mv.center), point(mv.center + mv.velocity_mps * v.prediction_s)};
    arrow.scale.x = 0.08;
    arrow.scale.y = 0.2;
    arrow.scale.z = 0.2;
    arrow.color = rgba(0.84f, 0.15f, 0.16f, 1.0f);
    a.markers.push_back(arrow);
  }
  return a;
}

}  // namespace mavplan::ros1
