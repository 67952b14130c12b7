// ROS 1 messages <-> mavplan types (plugins/drone_ros/src): PointCloud2 in any float32 x/y/z
// layout, the malformed ones refused with the reason; odometry checked; commands per preset;
// the visualisation markers pass RViz's own checks.
#include "cloud_codec.hpp"
#include "conversions.hpp"
#include "ros_drone_config.hpp"
#include "viz.hpp"

#include <gtest/gtest.h>

#include <mavplan/config.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <set>

namespace {

using namespace mavplan;
using namespace mavplan::ros1;

// A cloud with fields in `names`/`types` at the given offsets; points written as float32 at the
// x/y/z offsets.
sensor_msgs::PointCloud2 layout(std::uint32_t point_step,
                                std::vector<std::tuple<const char*, std::uint32_t, std::uint8_t>> fields,
                                std::uint32_t width, std::uint32_t height, std::uint32_t row_step) {
  sensor_msgs::PointCloud2 m;
  for (auto [name, offset, type] : fields) {
    sensor_msgs::PointField f;
    f.name = name;
    f.offset = offset;
    f.datatype = type;
    f.count = 1;
    m.fields.push_back(f);
  }
  m.point_step = point_step;
  m.width = width;
  m.height = height;
  m.row_step = row_step;
  m.data.assign(static_cast<std::size_t>(row_step) * height, 0);
  return m;
}

void put(sensor_msgs::PointCloud2& m, std::size_t byte, float v) { std::memcpy(m.data.data() + byte, &v, 4); }

constexpr std::uint8_t F32 = sensor_msgs::PointField::FLOAT32;

TEST(RosCloudCodec, EncodedCloudsDecodeToTheSamePoints) {
  PointCloud in;
  in.stamp_s = 12.5;
  for (int i = 0; i < 100; ++i) in.points.emplace_back(0.5f * i, -0.25f * i, 1.0f + i);
  const sensor_msgs::PointCloud2 m = encodeCloud(in, "velodyne", std::vector<std::uint16_t>(100, 7));
  EXPECT_EQ(m.point_step, 22u);  // x y z intensity ring time: ring and time unaligned
  EXPECT_EQ(m.header.frame_id, "velodyne");
  const DecodedCloud out = decodeCloud(m);
  ASSERT_TRUE(out.error.empty()) << out.error;
  ASSERT_EQ(out.cloud.points.size(), 100u);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(out.cloud.points[i], in.points[i]) << i;
  EXPECT_DOUBLE_EQ(out.cloud.stamp_s, 12.5);
}

TEST(RosCloudCodec, OrganisedCloudsWithPaddedRowsAndExtraFieldsAndNaNs) {
  // 3 x 2 organised, fields in z, intensity, x, y order, rows padded to 60 bytes.
  sensor_msgs::PointCloud2 m =
      layout(16, {{"z", 0, F32}, {"intensity", 4, F32}, {"x", 8, F32}, {"y", 12, F32}}, 3, 2, 60);
  for (std::uint32_t r = 0; r < 2; ++r)
    for (std::uint32_t c = 0; c < 3; ++c) {
      const std::size_t base = r * 60 + c * 16;
      put(m, base + 8, float(c));       // x
      put(m, base + 12, float(r));      // y
      put(m, base + 0, float(10 + c));  // z
      put(m, base + 4, 99.0f);          // intensity, ignored
    }
  put(m, 60 + 16 + 8, std::nanf(""));  // row 1, col 1: dropped
  m.data.resize(60 + 48);              // the last row needs no padding
  const DecodedCloud out = decodeCloud(m);
  ASSERT_TRUE(out.error.empty()) << out.error;
  EXPECT_EQ(out.non_finite, 1u);
  ASSERT_EQ(out.cloud.points.size(), 5u);
  EXPECT_EQ(out.cloud.points[0], Eigen::Vector3f(0, 0, 10));
  EXPECT_EQ(out.cloud.points[4], Eigen::Vector3f(2, 1, 12));
}

TEST(RosCloudCodec, MalformedCloudsAreRefusedWithTheReason) {
  auto good = [] { return layout(12, {{"x", 0, F32}, {"y", 4, F32}, {"z", 8, F32}}, 4, 1, 48); };
  ASSERT_TRUE(decodeCloud(good()).error.empty());
  auto refused = [](sensor_msgs::PointCloud2 m, const std::string& why) {
    const DecodedCloud d = decodeCloud(m);
    EXPECT_NE(d.error.find(why), std::string::npos) << "'" << d.error << "' should say '" << why << "'";
    EXPECT_TRUE(d.cloud.points.empty());
  };
  refused(layout(12, {{"x", 0, F32}, {"y", 4, F32}}, 4, 1, 48), "no field z");
  refused(layout(24, {{"x", 0, sensor_msgs::PointField::FLOAT64}, {"y", 8, F32}, {"z", 12, F32}}, 4, 1, 96),
          "field x is FLOAT64, not FLOAT32");
  refused(layout(12, {{"x", 0, F32}, {"y", 4, F32}, {"z", 10, F32}}, 4, 1, 48),
          "field z at offset 10 overruns");
  sensor_msgs::PointCloud2 big = good();
  big.is_bigendian = true;
  refused(big, "big-endian");
  sensor_msgs::PointCloud2 short_data = good();
  short_data.data.resize(47);
  refused(short_data, "data has 47 bytes, the header needs 48");
  sensor_msgs::PointCloud2 rows = good();
  rows.row_step = 40;
  refused(rows, "row_step 40 < width 4 x point_step 12");
  sensor_msgs::PointCloud2 huge = good();
  huge.width = 0x10000000u;  // x 12 bytes fits a row_step of 2^32 - 1
  huge.row_step = 0xffffffffu;
  huge.height = 0xffffffffu;  // 64-bit sizes: no overflow into a small number
  refused(huge, "the header needs");
  // An empty scan is no error: nothing was seen.
  sensor_msgs::PointCloud2 empty = good();
  empty.width = 0;
  EXPECT_TRUE(decodeCloud(empty).error.empty());
}

TEST(RosConversions, OdometryIsCheckedAndItsTwistTakenToTheWorldFrame) {
  nav_msgs::Odometry m;
  m.pose.pose.position.x = 1;
  m.pose.pose.position.z = 2;
  // Yawed +90 degrees: body x is world y.
  m.pose.pose.orientation.w = std::sqrt(0.5);
  m.pose.pose.orientation.z = std::sqrt(0.5);
  m.twist.twist.linear.x = 1.5;
  m.twist.twist.angular.z = 0.2;
  const OdometryResult body = fromOdometryMsg(m, TwistFrame::Body, 3.0);
  ASSERT_TRUE(body.odometry) << body.error;
  EXPECT_NEAR(body.odometry->velocity_mps.x(), 0.0, 1e-12);
  EXPECT_NEAR(body.odometry->velocity_mps.y(), 1.5, 1e-12);
  EXPECT_NEAR(body.odometry->yaw_rate_rps, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(body.odometry->stamp_s, 3.0);
  const OdometryResult world = fromOdometryMsg(m, TwistFrame::World, 3.0);
  EXPECT_NEAR(world.odometry->velocity_mps.x(), 1.5, 1e-12);

  nav_msgs::Odometry nan = m;
  nan.pose.pose.position.y = std::nan("");
  EXPECT_EQ(fromOdometryMsg(nan, TwistFrame::Body, 0).error, "position is not finite");
  nav_msgs::Odometry zero = m;
  zero.pose.pose.orientation = geometry_msgs::Quaternion();  // all zero: never filled
  zero.pose.pose.orientation.w = 0;
  EXPECT_NE(fromOdometryMsg(zero, TwistFrame::Body, 0).error.find("norm 0"), std::string::npos);
  nav_msgs::Odometry fast = m;
  fast.twist.twist.linear.y = INFINITY;
  EXPECT_EQ(fromOdometryMsg(fast, TwistFrame::Body, 0).error, "twist is not finite");
}

TEST(RosConversions, CommandsInEachPresetsMessage) {
  VelocityCommand c;
  c.velocity_mps = Vec3(1.0, -0.5, 0.25);
  c.yaw_rate_rps = 0.3;
  const geometry_msgs::Twist t = toTwist(c);
  EXPECT_EQ(t.linear.x, 1.0);
  EXPECT_EQ(t.linear.y, -0.5);
  EXPECT_EQ(t.linear.z, 0.25);
  EXPECT_EQ(t.angular.z, 0.3);
  // DJI's generic setpoint: east, north, up, yaw rate (rad/s, CCW), flag 0x49.
  const sensor_msgs::Joy j = toDjiJoy(c);
  ASSERT_EQ(j.axes.size(), 5u);
  EXPECT_FLOAT_EQ(j.axes[0], 1.0f);
  EXPECT_FLOAT_EQ(j.axes[1], -0.5f);
  EXPECT_FLOAT_EQ(j.axes[2], 0.25f);
  EXPECT_FLOAT_EQ(j.axes[3], 0.3f);
  EXPECT_EQ(static_cast<int>(j.axes[4]), 0x49);
}

TEST(RosDroneConfig, PresetsFillInNamesAndEveryNameCanBeOverridden) {
  auto config = [](const std::string& yaml) {
    return readRosDroneConfig(readPluginParams(ConfigNode::parse(yaml), rosDroneParamSpecs()));
  };
  const RosDroneConfig mavros = config("preset: mavros");
  EXPECT_EQ(mavros.odom_topic, "/mavros/local_position/odom");
  EXPECT_EQ(mavros.command_topic, "/mavros/setpoint_velocity/cmd_vel");
  EXPECT_EQ(mavros.command_type, CommandType::TwistStamped);
  EXPECT_TRUE(mavros.odom_twist_in_body);  // MAVROS publishes the twist in base_link
  EXPECT_EQ(mavros.world_frame, "map");
  const RosDroneConfig dji = config("preset: dji");
  EXPECT_EQ(dji.command_topic, "/dji_sdk/flight_control_setpoint_generic");
  EXPECT_EQ(dji.command_type, CommandType::DjiJoy);
  EXPECT_FALSE(dji.odom_twist_in_body);            // mavplan_ros dji-bridge publishes it in the world frame
  EXPECT_EQ(dji.arm_service, "/mavplan/dji/arm");  // the bridge's services
  EXPECT_EQ(dji.takeoff_service, "/mavplan/dji/takeoff");
  EXPECT_EQ(dji.land_service, "/mavplan/dji/land");
  EXPECT_EQ(dji.emergency_service, "/mavplan/dji/emergency");
  const RosDroneConfig plain = config("{odom_topic: /my/odom, command_type: twist}");
  EXPECT_EQ(plain.odom_topic, "/my/odom");
  EXPECT_EQ(plain.cloud_topic, "/mavplan/points");
  EXPECT_EQ(plain.command_type, CommandType::Twist);
  EXPECT_THROW(config("preset: px4"), ConfigError);
  EXPECT_THROW(config("command_rate_hz: 1"), ConfigError);  // PX4 OFFBOARD needs > 2 Hz
}

// What RViz's rviz::checkMarkerMsg / checkMarkerArrayMsg flag on a display (Noetic's
// marker_utils): a scale with a 0, a colour of alpha 0, a quaternion not of norm 1, non-finite
// values, an ARROW with other than 0 or 2 points, an (ns, id) added twice, and a DELETEALL after
// markers were added. Returns what is wrong, empty when RViz would show the display as OK.
std::string rvizComplaints(const visualization_msgs::MarkerArray& a) {
  std::string out;
  std::set<std::pair<std::string, int>> added;
  for (const visualization_msgs::Marker& m : a.markers) {
    const std::string who = m.ns + "/" + std::to_string(m.id) + ": ";
    if (m.action == visualization_msgs::Marker::DELETEALL && !added.empty())
      out += who + "DELETEALL after markers were added; ";
    if (m.action == visualization_msgs::Marker::ADD && !added.insert({m.ns, m.id}).second)
      out += who + "added twice; ";
    if (!(m.scale.x > 0 && m.scale.y > 0 && m.scale.z > 0)) out += who + "scale has a 0; ";
    if (!(m.color.a > 0)) out += who + "alpha 0; ";
    const auto& q = m.pose.orientation;
    const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
    if (!(std::abs(norm - 1.0) < 1e-3)) out += who + "quaternion norm " + std::to_string(norm) + "; ";
    if (!std::isfinite(m.pose.position.x) || !std::isfinite(m.pose.position.y) ||
        !std::isfinite(m.pose.position.z) || !std::isfinite(m.scale.x) || !std::isfinite(m.scale.y) ||
        !std::isfinite(m.scale.z))
      out += who + "non-finite pose or scale; ";
    for (const auto& p : m.points)
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        out += who + "non-finite point; ";
    if (m.type == visualization_msgs::Marker::ARROW && m.action == visualization_msgs::Marker::ADD &&
        m.points.size() != 0 && m.points.size() != 2)
      out += who + "arrow with " + std::to_string(m.points.size()) + " points; ";
    if (m.type == visualization_msgs::Marker::CUBE_LIST && m.points.empty()) out += who + "no points; ";
  }
  return out;
}

TEST(RosViz, MarkersPassRVizsChecksEvenForAOneCellStillFlatOrUnboundedMover) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  FlightView v;
  v.map_resolution_m = 0.2;
  v.map_points = {Vec3(1, 2, 3), Vec3(4, 5, 6)};
  v.prediction_s = 2.0;
  v.movers = {{Vec3(1, 1, 1), Vec3(1, 0, 0), 0.5, 0.0, 2.0},      // an ordinary walker
              {Vec3(3, 3, 1), Vec3(0, 0, 0), 0.0, 1.0, 1.0},      // seen in one cell, still, flat
              {Vec3(5, 5, 1), Vec3(0, 2, 0), 1e-9, 0.5, 0.6},     // a sliver
              {Vec3(7, 7, 1), Vec3(1, 1, 0), 0.4, -kInf, kInf},   // cut by the lidar's view: unbounded
              {Vec3(9, 9, 1), Vec3(kNaN, 0, 0), 0.4, 0.0, 2.0}};  // no velocity estimate
  const ros::Time stamp(10.0);
  const visualization_msgs::MarkerArray movers = moverMarkers(v, "world", stamp);
  // DELETEALL, then body + arrow each but the last (a body only: nothing to predict with).
  ASSERT_EQ(movers.markers.size(), 2u * v.movers.size());
  EXPECT_EQ(rvizComplaints(movers), "");
  EXPECT_EQ(rvizComplaints(mapMarkers(v, "world", stamp)), "");
  // The checker itself finds what the old markers had: a 0-radius body and a clear of alpha 0.
  visualization_msgs::MarkerArray broken = movers;
  broken.markers[1].scale.x = 0;
  broken.markers[0].color.a = 0;
  EXPECT_NE(rvizComplaints(broken).find("movers/0: scale has a 0"), std::string::npos);
  EXPECT_NE(rvizComplaints(broken).find("alpha 0"), std::string::npos);
  broken.markers[3].pose.position.z = kNaN;  // as an unbounded mover's body was drawn: 0.5 (-inf + inf)
  EXPECT_NE(rvizComplaints(broken).find("movers/2: non-finite pose or scale"), std::string::npos);
}

}  // namespace
