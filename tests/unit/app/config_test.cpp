// tests/unit/app/config_test.cpp — the layered configuration: overlays, validation, file:line errors.
#include <gtest/gtest.h>

#include "cli.hpp"
#include "config/config.hpp"
#include "pipeline_config.hpp"

namespace hc::app {
namespace {

const KeyDesc kTestKeys[] = {
    {"net.port", KeyType::integer, "502", 1, 65535, nullptr, "port"},
    {"net.bind", KeyType::string, "0.0.0.0", 0, 0, "15", "address"},
    {"gain", KeyType::real, "1.5", 0, 10, nullptr, "gain"},
    {"enabled", KeyType::boolean, "false", 0, 0, nullptr, "flag"},
    {"mode", KeyType::choice, "a", 0, 0, "a|b|c", "mode"},
    {"line.*.p0_mm", KeyType::vec3, nullptr, -1e5, 1e5, nullptr, "start point"},
    {"line.*.hysteresis_mm", KeyType::integer, "300", 0, 5000, nullptr, "hysteresis"},
    {"required.key", KeyType::integer, nullptr, 0, 10, nullptr, "must be set"},
};

TEST(Config, DefaultsAndOverlays) {
  Config c(kTestKeys);
  std::string err;
  ASSERT_TRUE(c.load_text("required.key = 3\n[net]\nport = 1502\n", "a.conf", err)) << err;
  ASSERT_TRUE(c.set_assignment("gain=2.25", "--set", err)) << err;
  ASSERT_TRUE(c.validate(err)) << err;
  EXPECT_EQ(c.get_int("net.port"), 1502);
  EXPECT_EQ(c.get_str("net.bind"), "0.0.0.0");
  EXPECT_DOUBLE_EQ(c.get_real("gain"), 2.25);
  EXPECT_FALSE(c.get_bool("enabled"));
  // A later overlay wins.
  ASSERT_TRUE(c.load_text("net.port = 9999 # comment\n", "site.conf", err)) << err;
  EXPECT_EQ(c.get_int("net.port"), 9999);
}

TEST(Config, UnknownKeyNamesFileAndLine) {
  Config c(kTestKeys);
  std::string err;
  EXPECT_FALSE(c.load_text("# comment\n\nnet.prot = 5\n", "site.conf", err));
  EXPECT_NE(err.find("site.conf:3"), std::string::npos) << err;
  EXPECT_NE(err.find("unknown key 'net.prot'"), std::string::npos) << err;
}

TEST(Config, OutOfRangeSaysExpectedForm) {
  Config c(kTestKeys);
  std::string err;
  EXPECT_FALSE(c.load_text("net.port = 70000\n", "b.conf", err));
  EXPECT_NE(err.find("b.conf:1"), std::string::npos) << err;
  EXPECT_NE(err.find("expected an integer 1..65535"), std::string::npos) << err;
  EXPECT_FALSE(c.load_text("mode = d\n", "b.conf", err));
  EXPECT_NE(err.find("one of {a,b,c}"), std::string::npos) << err;
  EXPECT_FALSE(c.load_text("gain = abc\n", "b.conf", err));
  EXPECT_FALSE(c.load_text("enabled = maybe\n", "b.conf", err));
  EXPECT_FALSE(c.load_text("net.bind = 1234567890123456\n", "b.conf", err));
  // The failed values left the old ones in place.
  EXPECT_EQ(c.get_int("net.port"), 502);
}

TEST(Config, MalformedLines) {
  Config c(kTestKeys);
  std::string err;
  EXPECT_FALSE(c.load_text("just some words\n", "m.conf", err));
  EXPECT_NE(err.find("m.conf:1: malformed line"), std::string::npos) << err;
  EXPECT_FALSE(c.load_text("ok = 1\n[broken\n", "m.conf", err));
  EXPECT_FALSE(c.load_text("= 5\n", "m.conf", err));
  EXPECT_FALSE(c.set_assignment("noequals", "--set", err));
  EXPECT_NE(err.find("expected key=value"), std::string::npos) << err;
}

TEST(Config, RequiredKeysAndInstances) {
  Config c(kTestKeys);
  std::string err;
  EXPECT_FALSE(c.validate(err));
  EXPECT_NE(err.find("required.key"), std::string::npos) << err;
  ASSERT_TRUE(c.load_text("required.key = 1\nline.door.hysteresis_mm = 200\n", "l.conf", err)) << err;
  EXPECT_FALSE(c.validate(err));  // line.door exists but lacks its p0_mm
  EXPECT_NE(err.find("line.door.p0_mm"), std::string::npos) << err;
  ASSERT_TRUE(c.load_text("line.door.p0_mm = 1, -2.5, 3000\nline.gallery.p0_mm = 0,0,1\n", "l.conf", err)) << err;
  ASSERT_TRUE(c.validate(err)) << err;
  auto inst = c.instances("line");
  ASSERT_EQ(inst.size(), 2u);
  EXPECT_EQ(inst[0], "door");
  EXPECT_EQ(inst[1], "gallery");
  Vec3 v = c.get_vec3("line.door.p0_mm");
  EXPECT_DOUBLE_EQ(v.y, -2.5);
  EXPECT_EQ(c.get_int("line.gallery.hysteresis_mm"), 300);
  EXPECT_FALSE(c.load_text("line.bad!name.p0_mm = 0,0,0\n", "l.conf", err));
  EXPECT_FALSE(c.load_text("line.door.p0_mm = 0,0\n", "l.conf", err));
}

TEST(Config, ARealKeyMayAllowZeroBelowItsRange) {
  const KeyDesc keys[] = {{"rate", KeyType::real, "30", 0.001, 240, "0", "rate; 0 = off"},
                          {"gain", KeyType::real, "1", 0.5, 2, nullptr, "gain"}};
  Config c(keys);
  std::string err;
  EXPECT_TRUE(c.set_assignment("rate=0", "--set", err)) << err;
  EXPECT_TRUE(c.set_assignment("rate=0.001", "--set", err)) << err;
  EXPECT_FALSE(c.set_assignment("rate=0.0005", "--set", err));
  EXPECT_NE(err.find("0 or a number 0.001..240"), std::string::npos) << err;
  EXPECT_FALSE(c.set_assignment("rate=-0.5", "--set", err));
  EXPECT_FALSE(c.set_assignment("gain=0", "--set", err));  // no "0" marker: 0 is out of range
  EXPECT_EQ(c.origin_of("rate"), "--set");
  EXPECT_EQ(c.origin_of("gain"), "default");
}

TEST(Config, SaveRoundTrip) {
  Config c(kTestKeys);
  std::string err;
  ASSERT_TRUE(c.load_text("required.key = 7\nnet.bind = \"\"\nmode = c\n", "r.conf", err)) << err;
  Config d(kTestKeys);
  ASSERT_TRUE(d.load_text(c.to_file_text(), "saved.conf", err)) << err;
  EXPECT_EQ(d.get_int("required.key"), 7);
  EXPECT_EQ(d.get_str("net.bind"), "");
  EXPECT_EQ(d.get_str("mode"), "c");
}

TEST(Config, SaveRoundTripKeepsSpacesAndQuotes) {
  // The console's `config set console.pin " 12"` then `config save` wrote `console.pin =  12`,
  // which reads back as "12" (found by tests/fuzz/fuzz_config.cpp).
  for (const std::string v : {"\" 12\"", "\"12 \"", "\"\t1\t\"", "\"\"x\"\"", "\"x", "\"x\r\"", "a # b"}) {
    Config c(kTestKeys);
    std::string err;
    ASSERT_TRUE(c.set("net.bind", v, Origin{"console", 0}, err)) << err;
    const std::string stored = c.get_str("net.bind");
    Config d(kTestKeys);
    ASSERT_TRUE(d.load_text(c.to_file_text(), "saved.conf", err)) << err;
    EXPECT_EQ(d.get_str("net.bind"), stored) << c.to_file_text();
  }
}

// The shipped boards' files are valid against the full schema.
TEST(Config, ShippedBoardsLoad) {
  for (const char* b : {"host-sim", "rpi4-bb2"}) {
    Config c;
    std::string err;
    EXPECT_TRUE(load_layered_config(std::string(HC_SOURCE_DIR) + "/board/" + b, "", {}, c, err)) << b << ": " << err;
  }
}

// Size bounds that no region can meet are a configuration error, not a silent "nobody is a person".
TEST(Config, ALabelMinimumAboveItsMaximumIsAnError) {
  for (const char* bad : {"vision.label.min_height_mm=2400", "vision.label.cut_min_height_mm=2400",
                          "vision.label.min_width_mm=1600"}) {
    Config c;
    std::string err;
    ASSERT_TRUE(load_layered_config(std::string(HC_SOURCE_DIR) + "/board/host-sim", "", {bad}, c, err)) << err;
    fw::PipelineConfig pc;
    EXPECT_FALSE(apply_tracking_keys(c, pc, err)) << bad;
    EXPECT_NE(err.find("vision.label"), std::string::npos) << err;
  }
  Config ok;
  std::string err;
  ASSERT_TRUE(load_layered_config(std::string(HC_SOURCE_DIR) + "/board/host-sim", "", {}, ok, err)) << err;
  fw::PipelineConfig pc;
  EXPECT_TRUE(apply_tracking_keys(ok, pc, err)) << err;
  EXPECT_EQ(pc.label.cut_min_height_mm, 450);
}

TEST(Config, FullSchemaHasNoDuplicateKeys) {
  auto s = full_schema();
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (std::size_t j = i + 1; j < s.size(); ++j) EXPECT_STRNE(s[i].key, s[j].key);
    EXPECT_TRUE(s[i].help && *s[i].help) << s[i].key;
  }
}

}  // namespace
}  // namespace hc::app
