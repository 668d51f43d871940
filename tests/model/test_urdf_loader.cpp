#include "skinaid/model/urdf_loader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "skinaid/core/diagnostics.hpp"
#include "support/robots.hpp"

using namespace skinaid;
using namespace skinaid::model;
using ::testing::HasSubstr;

namespace {

std::string error_of(const std::string& xml, const ChainSpec& spec = {}) {
  try {
    load_urdf_string(xml, "bad.urdf", spec);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no error>";
}

const char* kTwoLinks = R"(<robot name="r">
  <link name="a"/>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <link name="b"/>
</robot>)";

}  // namespace

TEST(UrdfLoader, ShippedRobotsLoad) {
  for (const auto& r : skinaid::testing::shipped_robots()) {
    const Model m = load_urdf_file(r.urdf, {"", r.tip});
    EXPECT_EQ(m.name(), r.name);
    EXPECT_EQ(m.links().back().name, r.tip);
    EXPECT_EQ(m.nq(), r.name == "asibot5" ? 5 : 6);
    for (const auto& l : m.links()) {
      if (l.name != r.tip) EXPECT_FALSE(l.geometry.empty()) << r.name << " " << l.name;
    }
  }
}

TEST(UrdfLoader, MergesFixedChildrenAndReadsLimits) {
  const Model m = load_urdf_file(skinaid::testing::shipped_robots()[0].urdf, {"", "tcp"});
  const Link& gripper = m.links()[static_cast<std::size_t>(m.link_index("link5"))];
  EXPECT_THAT(gripper.merged_links, ::testing::ElementsAre("finger_left", "finger_right"));
  ASSERT_EQ(gripper.geometry.size(), 3u);
  EXPECT_EQ(gripper.geometry[1].origin_link, "finger_left");
  EXPECT_NEAR(gripper.geometry[1].lMg.translation().y(), 0.055, 1e-12);
  EXPECT_NEAR(gripper.geometry[1].lMg.translation().z(), 0.11, 1e-12);
  EXPECT_DOUBLE_EQ(m.q_upper()[1], 2.0943951023931953);
  EXPECT_DOUBLE_EQ(m.v_limit()[4], 1.5);
}

TEST(UrdfLoader, AllJointTypesAndCapsules) {
  const Model m = load_urdf_string(skinaid::testing::kAllJointsUrdf, "all", {});
  ASSERT_EQ(m.nq(), 4);
  EXPECT_EQ(m.joints()[0].type, JointType::kPrismatic);
  EXPECT_EQ(m.joints()[3].type, JointType::kContinuous);
  EXPECT_EQ(m.joints()[4].type, JointType::kFixed);
  EXPECT_TRUE(std::isinf(m.q_upper()[3]));
  EXPECT_NEAR(m.joints()[2].axis.norm(), 1.0, 1e-15);
  EXPECT_EQ(m.joints()[2].axis_kind, AxisKind::kGeneral);
  EXPECT_EQ(m.joints()[3].axis_kind, AxisKind::kX);
  EXPECT_EQ(m.joints()[3].axis_sign, -1.0);
  EXPECT_EQ(m.links()[2].geometry[0].kind, Geometry::Kind::kCapsule);
  EXPECT_EQ(m.links().back().name, "ee");
}

TEST(UrdfLoader, ConfigurableBaseAndTip) {
  const auto r = skinaid::testing::shipped_robots()[1];
  const Model m = load_urdf_file(r.urdf, {"link2", "link5"});
  EXPECT_EQ(m.links().front().name, "link2");
  EXPECT_EQ(m.links().back().name, "link5");
  EXPECT_EQ(m.nq(), 3);
}

TEST(UrdfLoader, MissingFile) {
  try {
    load_urdf_file("/no/such/robot.urdf");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "/no/such/robot.urdf: file not found");
  }
}

TEST(UrdfLoader, MalformedXmlGivesLine) {
  const std::string msg = error_of("<robot name=\"r\">\n  <link name=\"a\">\n</robot>\n");
  EXPECT_THAT(msg, HasSubstr("bad.urdf:"));
  EXPECT_THAT(msg, HasSubstr("malformed XML"));
  EXPECT_THAT(error_of("<notarobot/>"), HasSubstr("no <robot> root element"));
}

TEST(UrdfLoader, UnknownLinkInJoint) {
  const std::string msg = error_of(R"(<robot name="r">
  <link name="a"/>
  <joint name="j1" type="fixed"><parent link="a"/><child link="ghost"/></joint>
</robot>)");
  EXPECT_THAT(msg, HasSubstr("bad.urdf:3: joint 'j1': unknown link 'ghost'"));
}

TEST(UrdfLoader, LoopIsRejected) {
  const std::string msg = error_of(R"(<robot name="r">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
  <joint name="j2" type="fixed"><parent link="b"/><child link="c"/></joint>
  <joint name="j3" type="fixed"><parent link="a"/><child link="c"/></joint>
</robot>)");
  EXPECT_THAT(msg, HasSubstr("bad.urdf:5: link 'c' has a second parent joint 'j3'"));
  EXPECT_THAT(msg, HasSubstr("loops are not allowed"));
  const std::string cycle = error_of(R"(<robot name="r">
  <link name="a"/><link name="b"/>
  <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
  <joint name="j2" type="fixed"><parent link="b"/><child link="a"/></joint>
</robot>)");
  EXPECT_THAT(cycle, HasSubstr("lies on a loop of joints"));
}

TEST(UrdfLoader, BranchingNeedsTip) {
  const std::string msg = error_of(R"(<robot name="r">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
  <joint name="j2" type="fixed"><parent link="a"/><child link="c"/></joint>
</robot>)");
  EXPECT_THAT(msg, HasSubstr("bad.urdf:2: the chain branches at link 'a' (children: b, c)"));
  EXPECT_THAT(msg, HasSubstr("--tip"));
}

TEST(UrdfLoader, UnknownBaseOrTipAndTipNotBelowBase) {
  EXPECT_THAT(error_of(kTwoLinks, {"nope", ""}),
              HasSubstr("base link 'nope' does not exist (links: a, b)"));
  EXPECT_THAT(error_of(kTwoLinks, {"", "nope"}), HasSubstr("tip link 'nope' does not exist"));
  EXPECT_THAT(error_of(kTwoLinks, {"b", "a"}),
              HasSubstr("tip link 'a' is not below base link 'b'"));
}

TEST(UrdfLoader, UnsupportedContentIsRejected) {
  EXPECT_THAT(error_of(R"(<robot name="r">
  <link name="a"><collision><geometry><mesh filename="x.stl"/></geometry></collision></link>
</robot>)"),
              HasSubstr("meshes are not supported"));
  EXPECT_THAT(
      error_of(R"(<robot name="r">
  <link name="a"/><link name="b"/>
  <joint name="free" type="floating"><parent link="a"/><child link="b"/></joint>
</robot>)"),
      HasSubstr("bad.urdf:3: joint 'free': only revolute, continuous, prismatic and fixed"));
  EXPECT_THAT(error_of(R"(<robot name="r">
  <link name="a"/><link name="b"/>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="1" upper="-1" velocity="1" effort="1"/></joint>
</robot>)"),
              HasSubstr("joint 'j': lower limit 1.000000 exceeds upper limit -1.000000"));
  // urdfdom's own complaints come through with its message.
  EXPECT_THAT(error_of(R"(<robot name="r">
  <link name="a"/><link name="b"/>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
</robot>)"),
              HasSubstr("urdfdom rejected the model"));
}

// Found by fuzz_urdf (10-minute run): a file ending in a UTF-8 lead byte made TinyXML 2.6 read
// past the end of the buffer (ASan: heap-buffer-overflow in TiXmlBase::ReadName). Invalid UTF-8
// and NUL bytes are refused with their line and column before TinyXML sees the text.
TEST(UrdfLoader, InvalidUtf8IsRefusedBeforeTheXmlParser) {
  const std::string good = kTwoLinks;
  EXPECT_THAT(error_of(good + "\xde"), HasSubstr("bad.urdf:6: malformed XML: not valid UTF-8"));
  EXPECT_THAT(error_of("<robot name=\"r\xc3\">\n</robot>"),
              HasSubstr("bad.urdf:1: malformed XML: not valid UTF-8"));
  EXPECT_THAT(error_of("<robot name=\"\xf0\x9f\x98\">\n</robot>"), HasSubstr("not valid UTF-8"));
  EXPECT_THAT(error_of("<robot name=\"\xc0\xaf\"/>"), HasSubstr("not valid UTF-8"));  // overlong
  EXPECT_THAT(error_of(std::string("<robot name=\"r\"/>\n\0<x/>", 23)),
              HasSubstr("bad.urdf:2: malformed XML: a NUL byte"));
  // Valid multi-byte text still loads (names in UTF-8).
  std::string named = good;
  named.replace(named.find("name=\"r\""), 8, "name=\"r\xc3\xa9\xe2\x82\xac\"");
  EXPECT_NO_THROW(load_urdf_string(named, "utf8.urdf", {}));
}
