#include "mkpose/util/options.h"

#include <gtest/gtest.h>

#include "mkpose/util/check.h"
#include "mkpose/util/error.h"

namespace mkpose {
namespace {

struct Demo {
  double radius_m = 0.05;
  int count = 5;
  bool enabled = true;
  std::string algorithm = "dis";
  bool Check(std::string* why) const {
    MKPOSE_CHECK_OPTION_GT(radius_m, 0.0);
    MKPOSE_CHECK_OPTION_GE(count, 1);
    return true;
  }
};

class OptionsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    r.Add("demo.radius_m", &d.radius_m, "a radius");
    r.Add("demo.count", &d.count, "a count");
    r.Add("demo.enabled", &d.enabled, "a switch");
    r.Add("demo.algorithm", &d.algorithm, "an algorithm", {"dis", "farneback"});
    r.AddCheck([this](std::string* why) { return d.Check(why); });
  }
  Demo d;
  OptionRegistry r;
};

TEST_F(OptionsTest, SetsEachType) {
  r.Set("demo.radius_m", "0.25");
  r.SetAssignment("demo.count=7");
  r.Set("demo.enabled", "false");
  r.Set("demo.algorithm", "farneback");
  EXPECT_DOUBLE_EQ(d.radius_m, 0.25);
  EXPECT_EQ(d.count, 7);
  EXPECT_FALSE(d.enabled);
  EXPECT_EQ(d.algorithm, "farneback");
  EXPECT_EQ(r.Get("demo.radius_m"), "0.25");
}

TEST_F(OptionsTest, UnknownNameListsValidOnes) {
  try {
    r.Set("demo.radius", "1");
    FAIL() << "no error";
  } catch (const OptionError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("unknown option 'demo.radius'"), std::string::npos) << m;
    EXPECT_NE(m.find("demo.radius_m"), std::string::npos) << m;
    EXPECT_NE(m.find("demo.algorithm"), std::string::npos) << m;
  }
}

TEST_F(OptionsTest, BadValuesAreRefused) {
  EXPECT_THROW(r.Set("demo.count", "3.5"), OptionError);
  EXPECT_THROW(r.Set("demo.radius_m", "abc"), OptionError);
  EXPECT_THROW(r.Set("demo.radius_m", "nan"), OptionError);
  EXPECT_THROW(r.Set("demo.enabled", "maybe"), OptionError);
  EXPECT_THROW(r.Set("demo.algorithm", "lucas"), OptionError);
  EXPECT_THROW(r.SetAssignment("demo.count"), OptionError);
  EXPECT_EQ(d.count, 5);  // unchanged by the failures
}

TEST_F(OptionsTest, CheckNamesFieldValueAndRule) {
  r.Set("demo.radius_m", "-1");
  try {
    r.CheckAll();
    FAIL() << "no error";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("demo.radius_m = -1 must be > 0.0"),
              std::string::npos)
        << e.what();
  }
}

// Two structs with the same field names, and a rule between two fields: the
// message names the dotted option, and when the user set another field than
// the one the rule names, that one too.
TEST(OptionsQualified, NamesTheDottedOptionAndWhatTheUserSet) {
  struct Box {
    double min_x = -1, max_x = 1;
    bool Check(std::string* why) const {
      MKPOSE_CHECK_OPTION(max_x > min_x, max_x, "> min_x");
      return true;
    }
  } a, b;
  OptionRegistry r;
  for (auto [box, prefix] : {std::pair{&a, "scene.a."}, std::pair{&b, "scene.b."}}) {
    r.Add(std::string(prefix) + "min_x", &box->min_x, "lower");
    r.Add(std::string(prefix) + "max_x", &box->max_x, "upper");
    r.AddCheck([box](std::string* why) { return box->Check(why); });
  }
  auto message = [&] {
    try {
      r.CheckAll();
    } catch (const OptionError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  r.Set("scene.b.min_x", "3");
  EXPECT_EQ(
      message(),
      "invalid option: scene.b.max_x = 1 must be > min_x (you set scene.b.min_x = 3)");
  r.Set("scene.b.min_x", "-1");
  r.Set("scene.b.max_x", "-2");
  EXPECT_EQ(message(), "invalid option: scene.b.max_x = -2 must be > min_x");
}

TEST_F(OptionsTest, YamlListsEffectiveValuesInOrder) {
  r.Set("demo.count", "9");
  EXPECT_EQ(r.ToYaml(),
            "demo.radius_m: 0.05\ndemo.count: 9\ndemo.enabled: true\ndemo.algorithm: dis\n");
}

TEST(FormatDouble, RoundTripsShortest) {
  EXPECT_EQ(FormatDouble(0.1), "0.1");
  EXPECT_EQ(FormatDouble(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(std::stod(FormatDouble(1.0 / 3.0)), 1.0 / 3.0);
  EXPECT_EQ(FormatDouble(15), "15");
}

}  // namespace
}  // namespace mkpose
