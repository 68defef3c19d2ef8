#include "ros2/wire_samples.h"

#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstring>

#include "builtin_interfacesPubSubTypes.h"
#include "geometry_msgsPubSubTypes.h"
#include "nav_msgsPubSubTypes.h"
#include "sensor_msgsPubSubTypes.h"
#include "std_msgsPubSubTypes.h"
#include "tf2_msgsPubSubTypes.h"

namespace cmap::ros2_test {
namespace {

using nlohmann::json;
namespace bi = builtin_interfaces::msg;
namespace gm = geometry_msgs::msg;
namespace nm = nav_msgs::msg;
namespace sm = sensor_msgs::msg;

// Values that differ from every value handed out before: each call advances the counter.
// Doubles and floats have full mantissas so a truncated or misaligned read shows.
class Distinct {
 public:
  double F64() { return 1000.0 + Next() + 1.0 / (n_ + 3.0); }
  float F32() { return static_cast<float>(Next()) + 0.1f; }
  std::uint32_t U32() { return 70000u + Next(); }
  std::int32_t I32() { return -100000 - static_cast<std::int32_t>(Next()); }
  std::uint8_t U8() { return static_cast<std::uint8_t>(1 + Next() % 250); }
  std::int8_t I8() { return static_cast<std::int8_t>(static_cast<int>(Next() % 250) - 125); }
  // Varying lengths, so whatever follows a string sits at varying alignments.
  std::string Str() {
    const unsigned n = Next();
    return "frame_" + std::string(n % 7, 'x') + std::to_string(n);
  }

 private:
  unsigned Next() { return ++n_; }
  unsigned n_ = 0;
};

// ---- fill: every field from `d` ----
bi::Time MakeTime(Distinct& d) {
  bi::Time t;
  t.sec(d.I32());
  t.nanosec(d.U32());
  return t;
}
std_msgs::msg::Header MakeHeader(Distinct& d) {
  std_msgs::msg::Header h;
  h.stamp(MakeTime(d));
  h.frame_id(d.Str());
  return h;
}
template <typename Xyz>
Xyz MakeXyz(Distinct& d) {
  Xyz v;
  v.x(d.F64());
  v.y(d.F64());
  v.z(d.F64());
  return v;
}
gm::Quaternion MakeQuaternion(Distinct& d) {
  gm::Quaternion q;
  q.x(d.F64());
  q.y(d.F64());
  q.z(d.F64());
  q.w(d.F64());
  return q;
}
gm::Pose MakePose(Distinct& d) {
  gm::Pose p;
  p.position(MakeXyz<gm::Point>(d));
  p.orientation(MakeQuaternion(d));
  return p;
}
std::array<double, 36> MakeCovariance(Distinct& d) {
  std::array<double, 36> c{};
  for (double& v : c) v = d.F64();
  return c;
}
gm::PoseWithCovariance MakePoseWithCovariance(Distinct& d) {
  gm::PoseWithCovariance p;
  p.pose(MakePose(d));
  p.covariance(MakeCovariance(d));
  return p;
}
gm::PoseStamped MakePoseStamped(Distinct& d) {
  gm::PoseStamped p;
  p.header(MakeHeader(d));
  p.pose(MakePose(d));
  return p;
}
gm::PoseWithCovarianceStamped MakePoseWithCovarianceStamped(Distinct& d) {
  gm::PoseWithCovarianceStamped p;
  p.header(MakeHeader(d));
  p.pose(MakePoseWithCovariance(d));
  return p;
}
gm::Twist MakeTwist(Distinct& d) {
  gm::Twist t;
  t.linear(MakeXyz<gm::Vector3>(d));
  t.angular(MakeXyz<gm::Vector3>(d));
  return t;
}
gm::TwistWithCovariance MakeTwistWithCovariance(Distinct& d) {
  gm::TwistWithCovariance t;
  t.twist(MakeTwist(d));
  t.covariance(MakeCovariance(d));
  return t;
}
gm::Transform MakeTransform(Distinct& d) {
  gm::Transform t;
  t.translation(MakeXyz<gm::Vector3>(d));
  t.rotation(MakeQuaternion(d));
  return t;
}
gm::TransformStamped MakeTransformStamped(Distinct& d) {
  gm::TransformStamped t;
  t.header(MakeHeader(d));
  t.child_frame_id(d.Str());
  t.transform(MakeTransform(d));
  return t;
}
sm::PointField MakePointField(Distinct& d) {
  sm::PointField f;
  f.name(d.Str());
  f.offset(d.U32());
  f.datatype(d.U8());
  f.count(d.U32());
  return f;
}
sm::PointCloud2 MakePointCloud2(Distinct& d) {
  sm::PointCloud2 c;
  c.header(MakeHeader(d));
  c.height(d.U32());
  c.width(d.U32());
  for (int i = 0; i < 3; ++i) c.fields().push_back(MakePointField(d));
  c.is_bigendian(true);
  c.point_step(d.U32());
  c.row_step(d.U32());
  for (int i = 0; i < 37; ++i) c.data().push_back(d.U8());  // odd: misaligns what follows
  c.is_dense(false);
  return c;
}
nm::Odometry MakeOdometry(Distinct& d) {
  nm::Odometry o;
  o.header(MakeHeader(d));
  o.child_frame_id(d.Str());
  o.pose(MakePoseWithCovariance(d));
  o.twist(MakeTwistWithCovariance(d));
  return o;
}
nm::Path MakePath(Distinct& d) {
  nm::Path p;
  p.header(MakeHeader(d));
  for (int i = 0; i < 3; ++i) p.poses().push_back(MakePoseStamped(d));
  return p;
}
nm::MapMetaData MakeMapMetaData(Distinct& d) {
  nm::MapMetaData m;
  m.map_load_time(MakeTime(d));
  m.resolution(d.F32());
  m.width(d.U32());
  m.height(d.U32());
  m.origin(MakePose(d));
  return m;
}
nm::OccupancyGrid MakeOccupancyGrid(Distinct& d) {
  nm::OccupancyGrid g;
  g.header(MakeHeader(d));
  g.info(MakeMapMetaData(d));
  for (int i = 0; i < 7; ++i) g.data().push_back(d.I8());
  return g;
}
tf2_msgs::msg::TFMessage MakeTFMessage(Distinct& d) {
  tf2_msgs::msg::TFMessage m;
  for (int i = 0; i < 2; ++i) m.transforms().push_back(MakeTransformStamped(d));
  return m;
}

// ---- to JSON with ROS 2's field names ----
json ToJson(const bi::Time& t) { return {{"sec", t.sec()}, {"nanosec", t.nanosec()}}; }
json ToJson(const std_msgs::msg::Header& h) {
  return {{"stamp", ToJson(h.stamp())}, {"frame_id", h.frame_id()}};
}
json ToJson(const gm::Vector3& v) { return {{"x", v.x()}, {"y", v.y()}, {"z", v.z()}}; }
json ToJson(const gm::Point& v) { return {{"x", v.x()}, {"y", v.y()}, {"z", v.z()}}; }
json ToJson(const gm::Quaternion& q) {
  return {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}};
}
json ToJson(const gm::Pose& p) {
  return {{"position", ToJson(p.position())}, {"orientation", ToJson(p.orientation())}};
}
json ToJson(const gm::PoseWithCovariance& p) {
  return {{"pose", ToJson(p.pose())}, {"covariance", p.covariance()}};
}
json ToJson(const gm::PoseStamped& p) {
  return {{"header", ToJson(p.header())}, {"pose", ToJson(p.pose())}};
}
json ToJson(const gm::PoseWithCovarianceStamped& p) {
  return {{"header", ToJson(p.header())}, {"pose", ToJson(p.pose())}};
}
json ToJson(const gm::Twist& t) {
  return {{"linear", ToJson(t.linear())}, {"angular", ToJson(t.angular())}};
}
json ToJson(const gm::TwistWithCovariance& t) {
  return {{"twist", ToJson(t.twist())}, {"covariance", t.covariance()}};
}
json ToJson(const gm::Transform& t) {
  return {{"translation", ToJson(t.translation())}, {"rotation", ToJson(t.rotation())}};
}
json ToJson(const gm::TransformStamped& t) {
  return {{"header", ToJson(t.header())},
          {"child_frame_id", t.child_frame_id()},
          {"transform", ToJson(t.transform())}};
}
json ToJson(const sm::PointField& f) {
  return {
      {"name", f.name()}, {"offset", f.offset()}, {"datatype", f.datatype()}, {"count", f.count()}};
}
template <typename T>
json ArrayJson(const std::vector<T>& items) {
  json out = json::array();
  for (const T& item : items) out.push_back(ToJson(item));
  return out;
}
json ToJson(const sm::PointCloud2& c) {
  return {{"header", ToJson(c.header())},
          {"height", c.height()},
          {"width", c.width()},
          {"fields", ArrayJson(c.fields())},
          {"is_bigendian", c.is_bigendian()},
          {"point_step", c.point_step()},
          {"row_step", c.row_step()},
          {"data", c.data()},
          {"is_dense", c.is_dense()}};
}
json ToJson(const nm::Odometry& o) {
  return {{"header", ToJson(o.header())},
          {"child_frame_id", o.child_frame_id()},
          {"pose", ToJson(o.pose())},
          {"twist", ToJson(o.twist())}};
}
json ToJson(const nm::Path& p) {
  return {{"header", ToJson(p.header())}, {"poses", ArrayJson(p.poses())}};
}
json ToJson(const nm::MapMetaData& m) {
  return {{"map_load_time", ToJson(m.map_load_time())},
          {"resolution", m.resolution()},
          {"width", m.width()},
          {"height", m.height()},
          {"origin", ToJson(m.origin())}};
}
json ToJson(const nm::OccupancyGrid& g) {
  return {{"header", ToJson(g.header())}, {"info", ToJson(g.info())}, {"data", g.data()}};
}
json ToJson(const tf2_msgs::msg::TFMessage& m) {
  return {{"transforms", ArrayJson(m.transforms())}};
}

// ---- the generated serialiser, as a DataWriter and DataReader use it ----
template <typename PubSub, typename Msg>
std::vector<char> Serialize(Msg msg) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&msg)());
  if (!type.serialize(&msg, &payload)) return {};
  return {payload.data, payload.data + payload.length};
}
template <typename PubSub, typename Msg>
std::optional<json> Deserialize(const std::vector<char>& bytes) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<std::uint32_t>(bytes.size());
  Msg msg;
  if (!type.deserialize(&payload, &msg)) return std::nullopt;
  return ToJson(msg);
}

template <typename PubSub, typename Msg>
WireCase Case(std::string stem, const Msg& msg) {
  return {std::move(stem), PubSub().getName(), ToJson(msg), Serialize<PubSub>(msg),
          &Deserialize<PubSub, Msg>};
}

std::vector<WireCase> MakeAll() {
  Distinct d;
  return {
      Case<bi::TimePubSubType>("builtin_interfaces.Time", MakeTime(d)),
      Case<std_msgs::msg::HeaderPubSubType>("std_msgs.Header", MakeHeader(d)),
      Case<gm::Vector3PubSubType>("geometry_msgs.Vector3", MakeXyz<gm::Vector3>(d)),
      Case<gm::PointPubSubType>("geometry_msgs.Point", MakeXyz<gm::Point>(d)),
      Case<gm::QuaternionPubSubType>("geometry_msgs.Quaternion", MakeQuaternion(d)),
      Case<gm::PosePubSubType>("geometry_msgs.Pose", MakePose(d)),
      Case<gm::PoseWithCovariancePubSubType>("geometry_msgs.PoseWithCovariance",
                                             MakePoseWithCovariance(d)),
      Case<gm::PoseStampedPubSubType>("geometry_msgs.PoseStamped", MakePoseStamped(d)),
      Case<gm::PoseWithCovarianceStampedPubSubType>("geometry_msgs.PoseWithCovarianceStamped",
                                                    MakePoseWithCovarianceStamped(d)),
      Case<gm::TwistPubSubType>("geometry_msgs.Twist", MakeTwist(d)),
      Case<gm::TwistWithCovariancePubSubType>("geometry_msgs.TwistWithCovariance",
                                              MakeTwistWithCovariance(d)),
      Case<gm::TransformPubSubType>("geometry_msgs.Transform", MakeTransform(d)),
      Case<gm::TransformStampedPubSubType>("geometry_msgs.TransformStamped",
                                           MakeTransformStamped(d)),
      Case<sm::PointFieldPubSubType>("sensor_msgs.PointField", MakePointField(d)),
      Case<sm::PointCloud2PubSubType>("sensor_msgs.PointCloud2", MakePointCloud2(d)),
      Case<nm::OdometryPubSubType>("nav_msgs.Odometry", MakeOdometry(d)),
      Case<nm::PathPubSubType>("nav_msgs.Path", MakePath(d)),
      Case<nm::MapMetaDataPubSubType>("nav_msgs.MapMetaData", MakeMapMetaData(d)),
      Case<nm::OccupancyGridPubSubType>("nav_msgs.OccupancyGrid", MakeOccupancyGrid(d)),
      Case<tf2_msgs::msg::TFMessagePubSubType>("tf2_msgs.TFMessage", MakeTFMessage(d)),
  };
}

}  // namespace

const std::vector<WireCase>& AllWireCases() {
  static const std::vector<WireCase> cases = MakeAll();
  return cases;
}

}  // namespace cmap::ros2_test
