#pragma once
// The executive's work as RViz messages (RosDrone::show): paths as nav_msgs/Path, the instance
// map as a CUBE_LIST, movers as cylinders with an arrow to where they are predicted in
// `prediction_s`. Every marker passes RViz's checks (tests/test_ros_codec.cpp): a mover seen in
// one cell is drawn 0.1 m wide, one of unbounded height (cut by the lidar's field of view) from
// the ground to 4 m above what is known, one without a velocity estimate without an arrow.
#include <mavplan/flight_view.hpp>

#include <nav_msgs/Path.h>
#include <visualization_msgs/MarkerArray.h>

#include <string>

namespace mavplan::ros1 {

nav_msgs::Path toPathMsg(const Path3& path, const std::string& frame, const ros::Time& stamp);
visualization_msgs::MarkerArray mapMarkers(const FlightView& view, const std::string& frame,
                                           const ros::Time& stamp);
visualization_msgs::MarkerArray moverMarkers(const FlightView& view, const std::string& frame,
                                             const ros::Time& stamp);

}  // namespace mavplan::ros1
